"""The main job end to end, in lockstep: twin (with undeclared effects) and daemon as processes
over zenoh on loopback, a client that monitors and tells the story: run 1 recorded, analyzed,
the running law augmented, run 2 recorded. Lockstep, so run 1's sinusoid repeats the
in-process run; one demo serves the story's checks, the run-to-run repeat and the viewer's
picture of its .rrd. The demo in real time: test_demo_realtime.py."""
import contextlib
import os
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import rerun as rr

from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.compose.demo import EFFECTS, REST_BEFORE_MOVE_S, RUNS, run_demo
from arcdrive.clients.compose.demo_summary import active_runs
from arcdrive.clients.compose.simulate import run_closed_loop
from arcdrive.clients.monitor.blueprint import build_blueprint, view_names
from arcdrive.clients.monitor.sink import ESTIMATE_COLOR, RUN_TIMELINE, TRUE_COLOR
from arcdrive.clients.recording import read_csv
from arcdrive.protocol.messages import PAPER_THETA
from arcdrive.runtime.tomlfile import parse_toml
from arcdrive.service.law import Controller, make_law
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage
from arcdrive.twin.config import effects_from_list

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "clients"))
from rrd_read import entities, scalar_series, static_component  # noqa: E402
from viewer_rig import color_share, pixels, screenshot  # noqa: E402

pytestmark = pytest.mark.slow
SHOTS = Path("out/screenshots")  # kept for a person to look at
ENCODER_COUNT_UM = 1.0           # the twin's encoder resolution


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
    5.667 vs 6.107 µm. The move is sent once the axis has rested after the sinusoid
    (``REST_BEFORE_MOVE_S``): sent at once, it started before the stage had settled when the
    client was quick, and one suite run's move differed (L2[e] 0.576 vs 0.582 µm)."""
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
    for out in (lockstep_run[0], tmp_path / "b"):
        data = read_csv(out / "run1.csv")
        (_, sine_end), (move_start, _) = active_runs(data["flags"])[:2]
        hold = data["e_m"][sine_end:move_start]
        # the move waited for the axis to rest: the hold is the wait's loop time at least (the
        # recorder lags the loop by a batch or so), and it ends at rest on the encoder's count
        assert len(hold) * 0.4e-3 >= REST_BEFORE_MOVE_S - 0.05, (out, len(hold))
        assert not np.any(hold[-25:]), (out, hold[-25:])


def _extensions(rrd: Path) -> list[str]:
    paper = {n for n, _ in PAPER_THETA}
    return sorted({p.split("/")[3] for p in entities(rrd) if p.startswith("/after/theta/")
                   and p.count("/") == 3 and p.split("/")[3] not in paper})


def test_each_run_s_tracking_error_peaks_where_its_record_does(lockstep_run):
    """The panel's peak is the record's: every series keeps its extremes, decimated or not,
    and the viewer draws them with MinMax aggregation, not the average it draws by default."""
    demo = lockstep_run[1]
    rrd = Path(demo["rrd_file"])
    series = scalar_series(rrd)
    for run, record in zip(RUNS, (demo["telemetry_file"], demo["story"]["after"]["telemetry_file"])):
        e_rec_um = 1e6 * np.abs(read_csv(Path(record))["e_m"])
        e_um = np.abs(series[f"/{run}/tracking/e"][1][:, 0])
        assert abs(e_um.max() - e_rec_um.max()) <= ENCODER_COUNT_UM, run
        assert static_component(rrd, f"/{run}/tracking/e", "SeriesLines:aggregation_policy")[0] == \
            [rr.components.AggregationPolicy.MinMax.value]


def test_the_viewer_opens_the_demo_recording_and_shows_every_panel(lockstep_run, tmp_path):
    """The operator's view: the demo's .rrd opened in the real rerun viewer, headless, with the
    blueprint the demo ships: run 1 and run 2 side by side as "before" and "after", their
    tracking errors overlaid from each run's first trajectory cycle, the law extensions' θ̂ of
    run 2 in panels of their own. A picture, not only a file that verifies."""
    demo = lockstep_run[1]
    runs = [demo["telemetry_file"], demo["story"]["after"]["telemetry_file"]]
    end_s = max(float(read_csv(Path(f))["t_s"][-1]) for f in runs)  # the .rrd holds every run
    rrd = Path(demo["rrd_file"])
    t_run = max(float(scalar_series(rrd, RUN_TIMELINE)[f"/{r}/tracking/e"][0][-1]) for r in RUNS)
    SHOTS.mkdir(parents=True, exist_ok=True)
    shot = screenshot(rrd, SHOTS / "demo_viewer.png", end_s, timeline=RUN_TIMELINE, at_s=t_run)
    assert shot.returncode == 0, shot.log[-3000:]
    assert "panicked" not in shot.log, shot.log[-3000:]
    assert shot.listening and shot.listening <= {"127.0.0.1"}, shot.listening

    shown = [view.name for view in shot.state.views]
    extensions = _extensions(rrd)
    assert len(extensions) == len(demo["story"]["law_extensions"]) > 0   # what augment added
    expected = view_names(build_blueprint(runs=RUNS))
    assert "tracking error e, before and after [µm]" in expected
    missing = set(expected) - set(shown)
    assert not missing, f"panels of the blueprint not shown: {sorted(missing)}"
    for name in extensions:   # each extension θ̂ in its own panel, in the after column alone
        assert len([v for v in shown if v.startswith(f"{name} [")]) == 1, (name, shown)
    assert "after: law extensions in their box [%: 0 = min, 100 = max]" in shown
    for view in shot.state.views:
        assert view.visible and not view.reports, (view.name, view.reports)

    rgb = pixels(shot.png)
    assert rgb.shape[0] >= 1000 and rgb.shape[1] >= 1700
    assert rgb.std() > 10, "the screenshot is blank"
    # the estimates and the twin's true values are drawn (orange and green lines), in each column
    half = rgb.shape[1] // 2
    for side in (rgb[:, :half], rgb[:, half:]):
        assert color_share(side, tuple(ESTIMATE_COLOR)) > 0.002
        assert color_share(side, tuple(TRUE_COLOR)) > 0.0005
    # and no panel is empty: every tile of the plot area holds some drawing
    grey = np.abs(rgb - rgb.mean(axis=-1, keepdims=True)).max(axis=-1)
    coloured = grey > 40
    rows, cols = 4, 6
    h, w = coloured.shape[0] // rows, coloured.shape[1] // cols
    empty = [(r, c) for r in range(rows) for c in range(cols)
             if not coloured[r * h:(r + 1) * h, c * w:(c + 1) * w].any()]
    assert not empty, f"tiles of the screenshot with nothing drawn: {empty}"
