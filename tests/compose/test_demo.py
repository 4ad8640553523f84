"""The main job end to end: twin (with undeclared effects) and daemon as processes over zenoh on
loopback, a client that monitors and tells the story: run 1 recorded, analyzed, the running law
augmented, run 2 recorded. Lockstep, so run 1's sinusoid repeats the in-process run."""
import contextlib
import os
import signal
import threading
import time

import psutil
import pytest

from arcdrive.clients.api.client import DriveClient
from arcdrive.protocol.errors import ArcdriveError
from arcdrive.clients.compose.demo import EFFECTS, run_demo
from arcdrive.runtime.tomlfile import parse_toml
from arcdrive.twin.config import effects_from_list
from arcdrive.clients.compose.simulate import run_closed_loop
from arcdrive.service.law import Controller, make_law
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage
from host_watch import HostWatch, blame_host

pytestmark = pytest.mark.slow


POSITION_ONLY = EFFECTS.split("[[effects]]\nkind = \"time_periodic\"")[0]


SINE_S = 5.0   # with 1 s ramps in and out, 3 s of full amplitude to find the ripple in


@pytest.fixture(scope="module")
def lockstep_run(tmp_path_factory):
    """One lockstep demo on the ripple alone, and the processes it left behind."""
    out = tmp_path_factory.mktemp("lockstep")
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    result = run_demo(out, "lockstep", sine_duration_s=SINE_S, say=lambda text: None,
                      effects=POSITION_ONLY)
    left = [p for p in psutil.Process().children(recursive=True) if p.pid not in before]
    return out, result, left


def test_demo_tracks_reports_and_cleans_up(lockstep_run):
    """The story on the demo's ripple alone: deterministic in lockstep (the 37 Hz force's
    phase at the start depends on when the command arrives, and with it the ripple's
    significance varied run to run: found in one run, not in the next)."""
    tmp_path, result, left = lockstep_run
    assert not left, f"demo left processes running: {left}"
    # stopped first, while the twin still answered its safe stop: on SIGTERM, not SIGKILL
    assert result["daemon_exit"] == 0
    log = (tmp_path / "serve.log").read_text()
    assert '"msg": "daemon stopped"' in log, log[-2000:]

    stage = Stage(effects=effects_from_list(parse_toml(POSITION_ONLY, "demo effects")["effects"]))
    ref = run_closed_loop(Controller(make_law("DCARC1")), stage, Sine(duration_s=SINE_S)).indices()
    sine = result["sine"]
    assert sine["samples"] == pytest.approx(SINE_S / 0.4e-3, abs=2)
    # over zenoh u travels in whole µV (README): seen L2[e] 0.606 vs 0.608 µm (3e-3 apart),
    # L2[u] 5e-4 apart; held at 2 %, six times the larger
    for key in ("L2e_um", "L2u_V"):
        assert sine[key] == pytest.approx(getattr(ref, key), rel=0.02)
    p2p = result["p2p"]
    # out and back, with the undeclared effects uncompensated (run 1)
    assert p2p is not None and p2p["e_M_um"] < 30 and p2p["e_rest_um"] <= 2.0
    assert result["p2p_report"]["completed"] and result["sine_report"]["completed"]
    assert result["recorded"]["gaps"] == 0 and result["monitor_samples"] >= result["recorded"]["samples"]
    for key in ("telemetry_file", "estimates_file", "rrd_file"):
        assert os.path.getsize(result[key]) > 10_000
    assert result["loop"]["cycles"] > SINE_S / 0.4e-3

    story = result["story"]
    found = {e["kind"]: e["params"] for e in story["effects"]}
    assert found["position_periodic"]["period_m"] == pytest.approx(0.0237, rel=0.03)
    assert story["active_after"] == len(story["law_extensions"]) >= 2   # sin and cos
    before, after = story["before"], story["after"]
    assert after["sine"]["L2e_um"] <= 0.8 * before["sine"]["L2e_um"]
    assert after["recorded"]["gaps"] == 0
    # the .rrd holds both runs
    assert result["monitor_samples"] >= before["recorded"]["samples"] + after["recorded"]["samples"]

def _pause_twin_during_p2p(monkeypatch, twin_cfg, pause_s: float, paused: list) -> None:
    """Stop the demo's twin process (SIGSTOP, found among this process's children by its
    config file) for ``pause_s`` 0.2 s after the point-to-point command is sent, then SIGCONT.
    ``paused`` gets (pid, the move still running at SIGSTOP, and at SIGCONT)."""
    send = DriveClient.move_sequence

    def move_sequence(self, moves, **kw):
        twins = [p.pid for p in psutil.Process().children(recursive=True)
                 if str(twin_cfg) in p.cmdline()]
        returned = threading.Event()

        def pause():
            time.sleep(0.2)
            try:
                for pid in twins:
                    os.kill(pid, signal.SIGSTOP)
                at_stop = not returned.is_set()
                time.sleep(pause_s)
                at_cont = not returned.is_set()
            finally:                              # never leave a twin stopped
                for pid in twins:
                    with contextlib.suppress(ProcessLookupError):
                        os.kill(pid, signal.SIGCONT)
            paused.extend((pid, at_stop, at_cont) for pid in twins)
        thread = None
        if not paused:
            thread = threading.Thread(target=pause, name="pause-twin")
            thread.start()
        try:
            return send(self, moves, **kw)
        finally:
            returned.set()
            if thread is not None:
                thread.join()
    monkeypatch.setattr(DriveClient, "move_sequence", move_sequence)


def test_lockstep_demo_repeats_its_indices_run_to_run(lockstep_run, tmp_path, monkeypatch):
    """What the README claims for lockstep: two demo runs print the same figures, to the
    digit, when no undeclared effect depends on time (a time-periodic force's phase at the
    trajectory's start depends on when the client's command arrives, which no lockstep fixes;
    with the demo's 37 Hz force two runs differed: L2[e] 0.838 vs 0.858 µm), however slowly
    the machine runs: run b's twin is stopped for 1 s in the middle of the move. With the
    demo's lockstep timeout at 0.5 s, as before, that pause cost two missed answers (a 0.8 s
    one: one, and the p2p's e_M went from 5.67 to 72 µm); one suite run had differed by
    5.667 vs 6.107 µm."""
    assert "time_periodic" not in POSITION_ONLY and "position_periodic" in POSITION_ONLY
    a = lockstep_run[1]
    paused: list[tuple[int, bool, bool]] = []
    _pause_twin_during_p2p(monkeypatch, tmp_path / "b" / "twin.toml", 1.0, paused)
    b = run_demo(tmp_path / "b", "lockstep", sine_duration_s=SINE_S, say=lambda text: None,
                 effects=POSITION_ONLY)
    loops = f"loop a {a['loop']}, loop b {b['loop']}"
    # the twin was found and stopped while the move ran, from start to end of the pause (the
    # loop cannot step a stopped twin in lockstep, unless it counts the answer missed)
    assert paused and all(at_stop and at_cont for _, at_stop, at_cont in paused), paused
    assert a["loop"]["missed_feedback"] == b["loop"]["missed_feedback"] == 0, loops
    for seg in ("sine", "p2p"):
        differ = {k: (a[seg][k], b[seg][k]) for k in a[seg] if a[seg][k] != b[seg][k]}
        assert not differ, f"{seg}: run to run, {differ}; {loops}"


def test_the_demo_in_real_time_tracks_as_lockstep_does_and_augment_helps(tmp_path):
    """`arcdrive demo --clock realtime`: the split exchange in real time, as deployed. Run 1
    within 10 µm on both trajectories; run 2, after augment, at most 0.8x run 1's L2[e]. The
    sinusoid's L2[e] against lockstep's (the in-process run of the same effects, which the
    lockstep demo repeats: 0.815 µm): the target is 1.10x; seen here 0.814-0.819 µm
    (1.00x) in four runs, run 2 0.51x (θ̂ reaches the daemon a round trip late, and the drive
    moves u_a on for the samples it lacks; without that: 0.87-0.89 µm, and 0.944 on a loaded
    host). Excused only by host stalls of the daemon's 50 ms feedback watchdog or more (a twin
    that silent faults the run)."""
    stage = Stage(effects=effects_from_list(parse_toml(EFFECTS, "demo effects")["effects"]))
    lockstep = run_closed_loop(Controller(make_law("DCARC1")), stage,
                               Sine(duration_s=10.0)).indices()
    with HostWatch() as host:
        try:
            result = run_demo(tmp_path, "realtime", sine_duration_s=10.0, say=lambda text: None)
            before, after = result["story"]["before"], result["story"]["after"]
            assert before["p2p"] is not None and after["p2p"] is not None, "a run ended early"
            assert before["sine"]["e_M_um"] <= 10.0 and before["p2p"]["e_M_um"] <= 10.0, before
            assert before["sine"]["L2e_um"] <= 1.10 * lockstep.L2e_um, (before["sine"],
                                                                         lockstep.L2e_um)
            assert after["sine"]["L2e_um"] <= 0.8 * before["sine"]["L2e_um"]
            assert before["recorded"]["gaps"] == 0 and after["recorded"]["gaps"] == 0
        except (AssertionError, ArcdriveError) as err:
            # a twin silent for the daemon's 50 ms watchdog faults the run (FEEDBACK_WATCHDOG)
            blame_host(host, err, over_ms=50.0)
            raise
    assert result["daemon_exit"] == 0
    print(f"\nreal time: sine L2[e] {before['sine']['L2e_um']:.3f} µm (lockstep "
          f"{lockstep.L2e_um:.3f}), after augment {after['sine']['L2e_um']:.3f}; e_M "
          f"{before['sine']['e_M_um']:.2f} / {before['p2p']['e_M_um']:.2f} µm")
