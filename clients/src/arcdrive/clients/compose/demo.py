"""The main job (``make demo``): on loopback, with zenoh's embedded peer mode and no router,
1. start the twin as a zenoh node with undeclared effects configured on the twin alone (a
   ripple of a period off the law's 60 mm harmonics and a time-periodic force), 2. start the
   daemon, 3. as a client: run 1 (the paper's sinusoid, then a fast point-to-point move out and
   back), recorded; analyze that recording alone; augment the running daemon's law with what
   was found (the daemon persists it); run 2, the same trajectories, recorded. Each run is also
   monitored into one rerun .rrd, run 1 as "before" and run 2 as "after", side by side, their
   tracking errors overlaid from the first cycle of each run's sinusoid, the law extensions'
   θ̂ of run 2 in panels of their own. Return the effects found, the
   indices of both runs and the loop statistics, and name the files left.

``clock = "lockstep"`` (default) advances the twin by exactly T_s per cycle with no delay, so
the indices repeat the in-process experiment; ``"realtime"`` is the service as deployed: the
daemon is the cycle master on its own deadlines and the twin answers each SYNC (one cycle of
computation delay, as a CiA 402 drive in a cyclic synchronous mode). Either way a run whose
e_M exceeds ``TRACKING_E_MAX_UM`` is reported as lost tracking.
"""
from __future__ import annotations

import contextlib
import socket
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.api.session import ZenohOptions
from arcdrive.clients.compose.demo_summary import segment_indices
from arcdrive.clients.compose import realtime_settings
from arcdrive.clients.compose.processes import ManagedProcess
from arcdrive.clients.compose.truth import true_theta
from arcdrive.clients.monitor.blueprint import build_blueprint
from arcdrive.clients.monitor.session import Monitor
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.clients.monitor.stream import LiveBlueprint, open_stream
from arcdrive.clients.recording import RecordWriter, read_csv
from arcdrive.clients.recording.session import Recorder
from arcdrive.runtime import realtime
from arcdrive.protocol.errors import AnalysisError, DriveFault, TrajectoryAborted
from arcdrive.protocol.messages import Move
from arcdrive.twin.params import StageParams

AXIS = "x"
SINE = {"amplitude_m": 0.05, "omega_rad_s": 4.0, "offset_m": 0.0}
P2P = {"target_m": 0.1, "v_max_m_s": 1.0, "a_max_m_s2": 12.0, "dwell_s": 1.0}
# out and back, so that run 2 starts where run 1 did
P2P_OUT_BACK = (Move(**P2P), Move(**(P2P | {"target_m": 0.0})))
# undeclared, on the twin alone: the law's model has the 60 mm ripple harmonics only (eq. 33)
EFFECTS = """
[[effects]]
kind = "position_periodic"   # a second magnet track: 23.7 mm is no harmonic of 60 mm
period_m = 0.0237
amplitude_v = 0.01
[[effects]]
kind = "time_periodic"       # a pump on the machine base
frequency_hz = 37.0
amplitude_v = 0.01
"""
COLUMNS = "time=t_s,position=y_m,input=u_v,reference=y_d_m"   # of an `arcdrive record` file
RUNS = ("before", "after")   # the .rrd's names of run 1 and run 2


TRACKING_E_MAX_UM = 10.0   # e_M beyond this on either trajectory: the demo lost tracking
# no telemetry this long: the daemon is gone (the recorder, the monitor, and in lockstep a
# waited-for move: lockstep runs at the machine's pace, and on a loaded machine the composed
# clients fall behind and telemetry pauses for seconds; over 2 s at load 8 on 2 cores ended a
# waited-for move at the client's own limit)
STALL_S = 30.0
REALTIME_LOOP, REALTIME_NODE = realtime_settings.loop_toml(), realtime_settings.node_toml()
# lockstep's promise is that two runs repeat, and an answer counted missed breaks it: the held
# command acts for one more cycle (at 0.5 s here, as before, a twin stopped 0.8 s mid-move cost
# one missed answer, and the p2p's e_M went from 5.67 to 72 um). 2 s is 90 times the
# longest host stall measured (22 ms, BENCHMARKS.md); later than that, the twin is gone or hung,
# and the demo's clients give up on it after STALL_S.
LOCKSTEP_TIMEOUT_S = 2.0
# lockstep has no deadlines to pin or prioritise for, but its round trips wait for halted CPUs
# just the same: the CPU latency hold alone
LOCKSTEP_LOOP = LOCKSTEP_NODE = f"cpu_latency_us = {realtime_settings.LOOP['cpu_latency_us']}\n"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write_configs(out: Path, endpoint: str, clock: str, effects: str = EFFECTS) -> tuple[Path, Path]:
    axis, twin = out / "daemon.toml", out / "twin.toml"
    axis.write_text(f'''# written by arcdrive demo
[loop]
clock = "{clock}"
lockstep_timeout_s = {LOCKSTEP_TIMEOUT_S:g}       # lockstep: a late answer is waited for, not missed
{REALTIME_LOOP if clock == "realtime" else LOCKSTEP_LOOP}[zenoh]
listen = ["{endpoint}"]
[axes.{AXIS}]
law = "DCARC1"
[axes.{AXIS}.drive]
backend = "zenoh"
''')
    twin.write_text(f'''# written by arcdrive demo: the default stage with undeclared effects (the daemon
# and the analyzer never read this file)
[node]
axis = "{AXIS}"
transport = "zenoh"
{REALTIME_NODE if clock == "realtime" else LOCKSTEP_NODE}[node.zenoh]
connect = ["{endpoint}"]
{effects}''')
    return axis, twin


@dataclass
class _Background:
    """A recorder or monitor running in a thread of the demo process."""

    thread: threading.Thread
    stop: callable


def _start_recorder(drive: DriveClient, path: Path) -> tuple[_Background, Recorder, threading.Event]:
    first = threading.Event()
    writer = RecordWriter(path)
    writer.__enter__()
    recorder = Recorder(drive, writer, idle_timeout_s=STALL_S, on_batch=lambda seq, total: first.set())

    def run() -> None:
        try:
            recorder.run()
        finally:
            writer.__exit__(None, None, None)
    thread = threading.Thread(target=run, name="demo-record")
    thread.start()
    return _Background(thread, recorder.stop), recorder, first


@dataclass(frozen=True)
class _Viewer:
    """Where the runs are monitored to: one recording, its blueprint kept up to date, and
    the client whose streams the monitors take."""

    drive: DriveClient
    rec: object
    blueprint: LiveBlueprint


def _start_monitor(viewer: _Viewer, run: str) -> tuple[_Background, RerunSink]:
    """A monitor of run ``run`` into the demo's recording; returns once it has a sample."""
    # the demo's twin: the default stage plus undeclared effects, so no d_n truth
    sink = RerunSink(viewer.rec, run=run, truth=true_theta(StageParams(), undeclared_effects=True),
                     on_theta=viewer.blueprint.for_run(run))
    monitor = Monitor(viewer.drive, sink, idle_timeout_s=STALL_S)

    def go() -> None:
        try:
            monitor.run()
        finally:
            sink.close()
    thread = threading.Thread(target=go, name=f"demo-monitor-{run}")
    thread.start()
    background = _Background(thread, monitor.stop)
    deadline = time.monotonic() + 30.0
    while sink.samples_taken == 0:
        if time.monotonic() > deadline or not thread.is_alive():
            background.stop()
            thread.join(30.0)
            raise TimeoutError("the monitor got no telemetry from the daemon within 30 s")
        time.sleep(0.02)
    return background, sink


REST_BEFORE_MOVE_S = 0.2    # loop time the axis holds after the sinusoid before the move is
                            # sent: it comes to rest (|e| reached 0 after 19 samples, 7.6 ms,
                            # in the lockstep demo), so the move starts from one state however
                            # soon a client could send it; sent at once, a lockstep run's move
                            # had differed from the next one's (L2[e] 0.576 against 0.582 µm)
CATCH_UP_STALL_S = 10.0     # a client logged nothing new for this long: stop waiting for it
CATCH_UP_MAX_S = 180.0      # and never wait longer than this in all


def _wait_caught_up(t_of, n_of, end_t_s: float) -> None:
    """Let a client (the rerun monitor, a recorder) take every sample up to loop time
    ``end_t_s``: on a loaded machine it lags behind the loop, so wait while it makes progress
    (``n_of()`` samples so far, ``t_of()`` the newest one's t_s), bounded."""
    start = last_change = time.monotonic()
    taken = n_of()
    while (t_of() or 0.0) < end_t_s - 1e-9:
        now = time.monotonic()
        if n_of() != taken:
            taken, last_change = n_of(), now
        if now - last_change > CATCH_UP_STALL_S or now - start > CATCH_UP_MAX_S:
            return
        time.sleep(0.05)


def _wait_monitor(sink, end_t_s: float) -> None:
    """The monitor up to the last recorded sample (rerun logging is the demo's heaviest work)."""
    _wait_caught_up(lambda: sink.t_logged_s, lambda: sink.samples_taken, end_t_s)


@contextlib.contextmanager
def _clients_placement(clock: str, say):
    """Real time: this process (the client: its zenoh sessions, the recorder, the rerun
    monitor) leaves the daemon's loop CPU to the loop and the answer path. Measured on this
    2-core machine (BENCHMARKS.md, "The demo in real time"): missed answers 5-15 % with the
    clients floating, 1.3-1.7 % with them kept off. The daemon and the twin, started before,
    keep their CPUs (a child takes its parent's when it starts)."""
    if clock != "realtime":
        yield None
        return
    loop_cpu = realtime_settings.LOOP["cpu"]
    with realtime.kept_off_cpus({loop_cpu}) as used:
        if used is not None:
            say(f"clients on CPU {', '.join(map(str, sorted(used)))}, off the loop's CPU {loop_cpu}")
        yield used


@contextlib.contextmanager
def daemon_and_twin(daemon_cfg: Path, twin_cfg: Path, logs: Path):
    """``arcdrive serve`` (listening), then ``arcdrive twin`` (connecting to it), their logs in
    ``logs``; yields the daemon's ``ManagedProcess``. Ended the other way round from how
    they started: the daemon first, while its drive still answers, so its safe stop (zero force,
    disable) is acknowledged and no lockstep cycle waits out its timeout for a twin that is gone."""
    with ManagedProcess(["serve", "--config", str(daemon_cfg)], logs / "serve.log", '"msg": "ready"') as daemon, \
            ManagedProcess(["twin", "--config", str(twin_cfg)], logs / "twin.log", f"twin {AXIS} ready"):
        try:
            yield daemon
        finally:
            daemon.stop()


def tracking_verdict(result: dict) -> dict:
    """e_M of each trajectory against ``TRACKING_E_MAX_UM``; a run that a fault (or anything
    else) ended early is lost as well, and named."""
    worst = {k: result[k]["e_M_um"] if result.get(k) else None for k in ("sine", "p2p")}
    story = result.get("story") or {}
    runs = (story.get("before") or {}, story.get("after") or {})
    ended = [f"run {k} ended early: {run['ended_early']}"
             for k, run in enumerate(runs, start=1) if run.get("ended_early")]
    ok = all(v is not None and v <= TRACKING_E_MAX_UM for v in worst.values()) and not ended
    verdict = {"e_M_um": worst, "threshold_um": TRACKING_E_MAX_UM, "ok": ok}
    return verdict | ({"ended_early": ended} if ended else {})


def run_demo(out: Path, clock: str = "lockstep", sine_duration_s: float = 10.0, say=print,
             effects: str = EFFECTS) -> dict:
    """``effects``: the twin's undeclared effects (TOML ``[[effects]]`` tables)."""
    out.mkdir(parents=True, exist_ok=True)
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    daemon_cfg, twin_cfg = write_configs(out, endpoint, clock, effects)
    (out / f"{AXIS}.extensions.toml").unlink(missing_ok=True)    # the story starts unlearned
    rrd = out / "demo.rrd"
    say(f"daemon and twin on {endpoint} ({clock}); logs in {out}")
    with daemon_and_twin(daemon_cfg, twin_cfg, out) as daemon:
        runs, analysis, status, active = _story(endpoint, clock, out, rrd, sine_duration_s, say)
        say("stopping the daemon (safe stop: 0 V, disabled), then the twin ...")
    stats = status.stats
    before, after = runs
    return {
        "clock": clock,
        "sine": before["sine"], "p2p": before["p2p"],            # run 1, as the summary prints
        "sine_report": before["sine_report"], "p2p_report": before["p2p_report"],
        "loop": {k: getattr(stats, k) for k in stats.__dataclass_fields__},
        "recorded": before["recorded"],
        "telemetry_file": before["telemetry_file"], "estimates_file": before["estimates_file"],
        "rrd_file": str(rrd), "monitor_samples": sum(r["monitored"]["samples"] for r in runs),
        "daemon_exit": daemon.returncode,     # 0: it stopped safely on SIGTERM
        "story": {"effects": analysis["effects"], "not_law_columns": analysis["not_law_columns"],
                  "law_extensions": analysis["law_extensions"], "analysis_file": analysis["file"],
                  "extensions_file": str(out / f"{AXIS}.extensions.toml"),
                  "active_after": len(active), "before": before, "after": after},
    }


def _story(endpoint: str, clock: str, out: Path, rrd: Path, sine_duration_s: float, say):
    """As a client of the running daemon: run 1, the analysis of its recording, the law
    augmented, run 2; each run monitored into ``rrd``."""
    options = ZenohOptions.resolve([endpoint])
    patience = {"telemetry_stale_s": STALL_S} if clock == "lockstep" else {}
    with _clients_placement(clock, say), DriveClient(AXIS, options, **patience) as drive, \
            DriveClient(AXIS, options) as mon_drive:
        rec = open_stream(save=rrd, blueprint=build_blueprint(runs=RUNS))
        viewer = _Viewer(mon_drive, rec, LiveBlueprint(rec, RUNS))
        try:
            say("run 1: the law as configured (the paper's regressor)")
            runs = [_run(drive, options, out / "run1.csv", sine_duration_s, say, (viewer, RUNS[0]))]
            say(f"analyzing {out / 'run1.csv'} (the recording alone) ...")
            analysis = _analyze(out / "run1.csv", out / "analysis.json", say)
            if analysis["specs"]:
                drive.augment(analysis["specs"])   # accepted: the axis is disabled
            say(f"augmented the running law with {len(analysis['specs'])} column(s); run 2")
            runs.append(_run(drive, options, out / "run2.csv", sine_duration_s, say, (viewer, RUNS[1])))
            status = drive.status()
            active = drive.extensions()
        finally:
            rec.flush()
            rec.disconnect()
    return runs, analysis, status, active


def _run(drive: DriveClient, options: ZenohOptions, telemetry: Path, sine_duration_s: float,
         say, monitored: tuple[_Viewer, str] | None = None) -> dict:
    """One run of the story, monitored as ``monitored`` = (viewer, run name) from before its
    record starts to after it ends (None: not monitored), and recorded to ``telemetry``: enable
    (θ̂ starts from θ̂(0)), the sinusoid, the point-to-point move out and back, disable."""
    with DriveClient(AXIS, options) as rec_drive:
        monitor_bg, sink = _start_monitor(*monitored) if monitored else (None, None)
        try:
            recorder_bg, recorder, first = _start_recorder(rec_drive, telemetry)
        except BaseException:
            if monitor_bg is not None:
                monitor_bg.stop()
                monitor_bg.thread.join(30.0)
            raise
        try:
            if not first.wait(30.0):
                raise TimeoutError("no telemetry from the daemon within 30 s")
            drive.select_law("DCARC1")
            drive.enable()
            sine = p2p = ended = None
            try:
                say(f"  sinusoid 0.05 sin 4t for {sine_duration_s:g} s ...")
                sine = drive.move_sine(**SINE, duration_s=sine_duration_s, wait=True)
                _wait_caught_up(lambda: recorder.summary.t_last_s, lambda: recorder.summary.samples,
                                (recorder.summary.t_last_s or 0.0) + REST_BEFORE_MOVE_S)
                say("  point-to-point to +0.1 m and back at 1 m/s, 12 m/s² ...")
                p2p = drive.move_sequence(P2P_OUT_BACK, wait=True)
                drive.stop(wait=True)
            except (DriveFault, TrajectoryAborted) as err:
                ended = str(err)            # the run's record and indices up to here still count
                say(f"  the run ended early: {ended}")
            off = drive.disable()
            if ended is not None:
                drive.clear_fault()         # the next run starts from a disabled, clear axis
            # the record is complete only once it holds the cycle of the disable
            _wait_caught_up(lambda: recorder.summary.t_last_s, lambda: recorder.summary.samples,
                            off.t_s)
        finally:
            recorder_bg.stop()                  # the record is complete: all it kept is on disk
            recorder_bg.thread.join(30.0)
            if monitor_bg is not None:
                _wait_monitor(sink, recorder.summary.t_last_s or 0.0)
                monitor_bg.stop()
                monitor_bg.thread.join(30.0)
    data = read_csv(telemetry)
    return {"sine": segment_indices(data, 0), "p2p": segment_indices(data, 1),
            "sine_report": _report(sine), "p2p_report": _report(p2p),
            "recorded": {"samples": recorder.summary.samples, "gaps": len(recorder.summary.gaps)},
            "monitored": None if sink is None else {
                "samples": sink.samples_taken, "points": sink.points_logged,
                "not_logged": sink.samples_taken - sink.points_logged},
            "ended_early": ended,
            "telemetry_file": str(telemetry), "estimates_file": str(recorder.writer.estimates_path),
            "end_t_s": float(data["t_s"][-1])}


def _analyze(recording: Path, out_json: Path, say=print) -> dict:
    """The analyzer on the recording alone; its JSON (what `arcdrive augment` reads) is kept.
    A recording it cannot analyze (a run a fault ended early) adds nothing to the law."""
    import json

    from arcdrive.clients.ident import analyze, finite, law_extensions, load, parse_columns

    try:
        result = analyze(load(recording, parse_columns(COLUMNS)))
    except AnalysisError as err:
        say(f"  not analyzed: {err}")
        return {"effects": [], "law_extensions": [], "specs": (), "file": None,
                "not_law_columns": [f"nothing: the analysis refused run 1 ({err})"]}
    doc = result.to_dict()
    out_json.write_text(json.dumps(finite(doc), indent=2))
    return {"effects": doc["effects"], "law_extensions": doc["law_extensions"],
            "not_law_columns": doc["not_law_columns"], "specs": law_extensions(result).specs,
            "file": str(out_json)}


def _report(result) -> dict | None:
    r = None if result is None else result.report
    return None if r is None else {"completed": r.completed, "duration_s": r.duration_s,
                                   "final_e_um": r.final_e_m * 1e6, "max_abs_e_um": r.max_abs_e_m * 1e6}
