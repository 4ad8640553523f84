"""``python -m arcdrive.clients.compose.bench_flood [TRIALS [PORT]]``: emergency stops under each flood
an attacker can aim at the stop path, and without one, in the same run.

Daemon (axes x, y, real time, the [loop] settings of ``realtime_settings``) and two twins as
processes on loopback. Phases, each with its flooder process (``flooders``) running through
all of its trials:
- ``baseline``: no flood;
- ``safety``: non-stops and copies of one captured Stop on y's own safety key (the daemon's);
- ``drive_safety``: the same on y's ``drive/safety``, the drive's own safety input;
- ``sessions``: refused Moves on x, each from a new session id; the trials start once the
  daemon's session table is full (``[intake] sessions_max``, as shipped), so every new session makes an eviction;
- ``viewer``: Status queries on y with invented session ids, 64 waiting for answers at once;
- ``other_axis``: ResetEstimates from one session on x's control key;
- ``daemon_stopped``: no flood, the daemon held with SIGSTOP while each stop is put, in a
  routed topology of its own (``flood_stopped``).
Each trial is what a new CLI call does: a new session asks Status, clears the fault, enables
y, then sends an EmergencyStop. Per phase: trials whose stop was applied (COMMAND_ACCEPTED, and
y's Status shows EMERGENCY_STOP after it), trials whose Status/ClearFault/Enable failed, the
cycles from the put (``DriveClient.put_monotonic_s``, the instant before zenoh was handed the
stop) to the deadline of the cycle that carried it (the accepted event's t_s against the
loop's t = 0, which the daemon's "ready" line gives on this host's monotonic clock), the wall
time from the call of ``command`` until its answer came back (p50/p99/max), and the client's
own time from that call to the put (p50/p99: building the stop, in a process that meanwhile
decodes every event of the axis). The drive's side, per phase: the twin of y takes the E-stop
from its own safety input (``drive/safety``) and logs when it applied it (``safety_record``);
each trial is matched to that line by its session and seq, and the drive latency is its time
minus the put. Zenoh's one-way latency in the same phase, while its flood runs: probes from
the trials' session to a receiver placed as the drive's safety input is (``probe``: a key of
its own, which no flood reaches, as none but ``drive_safety``'s reaches the drive's), at least
200 a phase, spread over its trials, each timed from the instant before its put as well. The
drive's targets (``flood_report``): every E-stop applied by the drive, and its p99 within the
phase's one-way p99 (of a sample as large as the trials') plus one cycle; and strictly, each
trial within the one-way p99 of a phase without a flood plus one cycle. The last lines say met
or missed, and the exit code is 0 only if every target is met.
The watchdog is set to 4 s (and the following-error window to 20 mm) so the figures run to
the end on a shared host; the deployed watchdog would trip on the twins' starvation.
"""
from __future__ import annotations

import json
import secrets
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.clients.compose import flood_stopped, realtime_settings
from arcdrive.clients.compose.demo import free_port
from arcdrive.clients.compose.flood_report import PERIOD_S, all_met, drive_columns, format_table, pct
from arcdrive.clients.compose.probe import Prober, ProbeSink
from arcdrive.clients.compose.processes import ManagedProcess, end_group
from arcdrive.protocol.enums import EventKind, Fault
from arcdrive.protocol.errors import ArcdriveError
from arcdrive.protocol.messages import EmergencyStop
from arcdrive.twin.node import safety_record

PHASES = {"baseline": None, "safety": ("safety", "y"), "drive_safety": ("drive_safety", "y"),
          "sessions": ("sessions", "x"),
          "viewer": ("viewer", "y"), "other_axis": ("control", "x")}
SESSIONS_FULL = 65_536        # the daemon's session table as shipped ([intake] sessions_max)
FILL_S_MAX = 300.0            # the sessions phase starts its trials after this at the latest
LATE_S = 3.0                  # a phase's last probes and drive records are waited for this long


def _configs(work: Path, ep: str) -> tuple[Path, list[Path]]:
    body = ('[loop]\nclock = "realtime"\n' + realtime_settings.loop_toml() + '[zenoh]\nmode = "peer"\n'
            f'listen = ["{ep}"]\n')
    for a in ("x", "y"):
        body += (f'[axes.{a}]\nlaw = "DCARC1"\n[axes.{a}.drive]\nbackend = "zenoh"\n'
                 f'[axes.{a}.safety]\nwatchdog_s = 4.0\ntracking_error_max_m = 0.02\n')
    (work / "xy.toml").write_text(body)
    twins = []
    for a in ("x", "y"):
        t = work / f"twin-{a}.toml"
        t.write_text(f'[node]\naxis = "{a}"\ntransport = "zenoh"\n' + realtime_settings.node_toml() +
                     f'[node.zenoh]\nmode = "peer"\nconnect = ["{ep}"]\n')
        twins.append(t)
    return work / "xy.toml", twins


def loop_origin_s(serve_log: Path) -> float:
    """The daemon's loop t = 0 on this host's monotonic clock (one clock for every process
    here), from its "ready" line: cycle n's deadline is t0 + n T, and an Event's t_s is n T."""
    for line in serve_log.read_text().splitlines():
        if '"msg": "ready"' in line:
            return float(json.loads(line)["loop_t0_monotonic_s"])
    raise RuntimeError(f"no ready line in {serve_log}")


def flooder(kind: str, axis: str, *target: str, duration_s: float = 3600.0) -> subprocess.Popen:
    """A flooder process in its own group, flooding once it prints "flooding"; ``target`` is
    an endpoint or ``--zenoh-config FILE``."""
    p = subprocess.Popen([sys.executable, "-m", "arcdrive.clients.compose.flooders", kind, axis,
                          str(duration_s), *target], stdout=subprocess.PIPE, text=True,
                         start_new_session=True)
    line = p.stdout.readline()
    if "flooding" not in line:
        end_group(p, 5.0)
        raise RuntimeError(f"the {kind} flooder did not start: {line!r}")
    return p


def sent_by(p: subprocess.Popen) -> int:
    """End a flooder (SIGTERM: it stops and prints its count); what it sent, as far as it
    said (it prints its count now and then, in case it must be killed)."""
    end_group(p, 10.0)
    counts = [w for w in p.stdout.read().split() if w.isdigit()]
    p.stdout.close()
    return int(counts[-1]) if counts else 0


def new_session(y: DriveClient) -> tuple[int, str | None]:
    """A trial's start, as a new CLI call's: a new session asks Status, clears and enables;
    its session id, and why that failed (None if it did not)."""
    session = y.session_id = secrets.randbits(64) | 1
    y.daemon_id = None
    try:
        y.clear_fault()
        y.enable()
        time.sleep(0.02)
    except Exception as err:  # noqa: BLE001 - counted: what a flood did to the operator
        return session, str(err)[:120]
    return session, None


def _trial(y: DriveClient, t0_s: float) -> dict:
    """One new CLI call's worth: a new session asks Status, clears, enables, stops."""
    session, setup_failed = new_session(y)
    y.put_monotonic_s = None
    t_call = time.monotonic()
    try:
        seq, ev = y.command(EmergencyStop())
    except Exception as err:  # noqa: BLE001 - counted as not applied, with why
        return {"applied": False, "why": str(err)[:120], "setup_failed": setup_failed,
                "session": session, "seq": None, "t_call_s": t_call,
                "t_put_s": y.put_monotonic_s}
    answer_s = time.monotonic() - t_call
    t_put = y.put_monotonic_s
    applied = ev.kind is EventKind.COMMAND_ACCEPTED
    try:
        applied = applied and bool(y.status().faults & Fault.EMERGENCY_STOP)
    except Exception:  # noqa: BLE001 - accepted; its effect unconfirmed is not applied
        applied = False
    return {"applied": applied, "setup_failed": setup_failed, "answer_s": answer_s,
            "cycles": (t0_s + ev.t_s - t_put) / PERIOD_S, "session": session, "seq": seq,
            "t_call_s": t_call, "t_put_s": t_put}


def _drive_records(twin_log: Path, sessions: set[int]) -> list[safety_record.SafetyApplied]:
    """The twin's records of applied stops, once every session of ``sessions`` has one (or
    after LATE_S: the log is written by another thread as the twin prints)."""
    deadline = time.monotonic() + LATE_S
    while True:
        records = safety_record.parse(twin_log.read_text().splitlines())
        if sessions <= {r.session_id for r in records} or time.monotonic() > deadline:
            return records
        time.sleep(0.05)


def _phase(name: str, y: DriveClient, x: DriveClient, trials: int, ep: str, t0_s: float,
           probes: tuple[Prober, ProbeSink], twin_log: Path) -> dict:
    flood = PHASES[name]
    print(f"phase {name}: {trials} trials", file=sys.stderr, flush=True)
    p = flooder(*flood, ep) if flood else None
    t_start = time.monotonic()
    try:
        sessions = _count_now(x, "intake_sessions", 0.0)
        while name == "sessions" and time.monotonic() - t_start < FILL_S_MAX:
            sessions = _count_now(x, "intake_sessions", sessions)
            if sessions >= SESSIONS_FULL:
                break
            time.sleep(2.0)
        s0, t0 = _stats(y), time.monotonic()
        with probes[0].spread() as numbers:
            results = [_trial(y, t0_s) for _ in range(trials)]
            wall_s = time.monotonic() - t0
        probes[1].wait_for(numbers, LATE_S)
        s1 = _stats(y)
    finally:
        sent = sent_by(p) if p is not None else 0
    ok = [r for r in results if r["applied"]]
    cyc = sorted(r["cycles"] for r in ok)
    ans = sorted(r["answer_s"] * 1e3 for r in ok)
    pre = sorted((r["t_put_s"] - r["t_call_s"]) * 1e3 for r in results if r["t_put_s"] is not None)
    records = _drive_records(twin_log, {r["session"] for r in results if r["t_put_s"] is not None})
    return {"phase": name, "flood_per_s": round(sent / (time.monotonic() - t_start)) if p else 0,
            "applied": len(ok), "trials": trials,
            "setup_failed": sum(r["setup_failed"] is not None for r in results),
            "why_not": sorted({r.get("why") or r.get("setup_failed") for r in results
                               if not r["applied"] or r["setup_failed"]} - {None})[:3],
            "cycles": [pct(cyc, 0.5), pct(cyc, 0.99), cyc[-1] if cyc else None],
            "answer_ms": [pct(ans, 0.5), pct(ans, 0.99), ans[-1] if ans else None],
            "before_put_ms": [pct(pre, 0.5), pct(pre, 0.99)],
            "y_missed_feedback": _delta(s0, s1, "missed_feedback"),
            "y_overruns": _delta(s0, s1, "overruns"), "wall_s": round(wall_s, 1),
            "sessions_at_start": int(sessions),
            "sessions_forgotten": int(_count(x, "intake_sessions_forgotten")),
            **drive_columns(results, records, probes[0].sent, probes[1].arrived, list(numbers))}


def _count(c: DriveClient, name: str) -> float:
    return next((e.value for e in c.config().entries if e.key == f"count.{name}"), 0.0)


def _stats(c: DriveClient, tries: int = 3):
    """The axis' loop stats, or None when ``tries`` Status queries went unanswered (a flood of
    Status queries, the viewer phase's, answers the trial's late)."""
    for _ in range(tries):
        try:
            return c.status().stats
        except ArcdriveError:
            pass
    return None


def _delta(s0, s1, name: str) -> int | None:
    return None if s0 is None or s1 is None else getattr(s1, name) - getattr(s0, name)


def _count_now(c: DriveClient, name: str, last: float) -> float:
    """``_count``, or ``last`` when the query went unanswered (the flooded daemon answers late)."""
    try:
        return _count(c, name)
    except ArcdriveError:
        return last


def main(argv: list[str] | None = None) -> int:
    """``[TRIALS [PORT]]``: 100 trials a phase, on a free loopback port, unless given."""
    args = sys.argv[1:] if argv is None else argv
    trials = int(args[0]) if args else 100
    port = int(args[1]) if len(args) > 1 else free_port()   # a fixed port collides with another run
    ep = f"tcp/127.0.0.1:{port}"
    with tempfile.TemporaryDirectory(prefix="arcdrive-flood-") as tmp:
        work = Path(tmp)
        daemon, twins = _configs(work, ep)
        with ManagedProcess(["serve", "--config", str(daemon)], work / "serve.log", '"msg": "ready"'), \
                ManagedProcess(["twin", "--config", str(twins[0])], work / "tx.log", "twin x ready"), \
                ManagedProcess(["twin", "--config", str(twins[1])], work / "ty.log", "twin y ready"), \
                ProbeSink("y", ep, work / "probe.log") as sink:
            t0_s = loop_origin_s(work / "serve.log")
            opts = ZenohOptions.resolve([ep], env={})
            with DriveClient("x", opts) as x, DriveClient("y", opts) as y:
                x.status()
                x.enable()
                prober = Prober(y.session, "y")
                _probes_in_sight(prober, sink)
                rows = [_phase(name, y, x, trials, ep, t0_s, (prober, sink), work / "ty.log")
                        for name in PHASES]
        print(f"phase {flood_stopped.NAME}: {trials} trials", file=sys.stderr, flush=True)
        rows.append(flood_stopped.stopped_phase(work, trials, new_session))   # its own topology
    print(format_table(rows, SESSIONS_FULL))
    print(json.dumps(rows))
    return 0 if all_met(rows) else 1


def _probes_in_sight(prober: Prober, sink: ProbeSink, timeout_s: float = 20.0) -> None:
    """Probe until the sink reads one: its subscription has reached the prober's session."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if sink.wait_for([prober.put()], 0.05):
            return
    raise RuntimeError(f"no probe reached the probe sink within {timeout_s:g} s")


if __name__ == "__main__":
    raise SystemExit(main())
