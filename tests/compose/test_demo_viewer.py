"""The operator's view: the .rrd that ``make demo`` leaves, opened in the real rerun viewer,
headless, with the blueprint the demo ships: run 1 and run 2 side by side as "before" and
"after", their tracking errors overlaid from each run's first trajectory cycle, the law
extensions' θ̂ of run 2 in panels of their own. A picture, not only a file that verifies."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import rerun as rr

from arcdrive.clients.compose.demo import RUNS, run_demo
from arcdrive.clients.monitor.blueprint import build_blueprint, view_names
from arcdrive.clients.monitor.sink import ESTIMATE_COLOR, RUN_TIMELINE, TRUE_COLOR
from arcdrive.clients.recording import read_csv
from arcdrive.protocol.messages import PAPER_THETA

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "clients"))
from rrd_read import entities, scalar_series, static_component  # noqa: E402
from viewer_rig import color_share, pixels, screenshot  # noqa: E402

pytestmark = pytest.mark.slow
SHOTS = Path("out/screenshots")  # kept for a person to look at
ENCODER_COUNT_UM = 1.0           # the twin's encoder resolution


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    return run_demo(out, "lockstep", say=lambda text: None)  # real time faults on a loaded VM


def _extensions(rrd: Path) -> list[str]:
    paper = {n for n, _ in PAPER_THETA}
    return sorted({p.split("/")[3] for p in entities(rrd) if p.startswith("/after/theta/")
                   and p.count("/") == 3 and p.split("/")[3] not in paper})


def test_each_run_s_tracking_error_peaks_where_its_record_does(demo):
    """The panel's peak is the record's: every series keeps its extremes, decimated or not,
    and the viewer draws them with MinMax aggregation, not the average it draws by default."""
    rrd = Path(demo["rrd_file"])
    series = scalar_series(rrd)
    for run, record in zip(RUNS, (demo["telemetry_file"], demo["story"]["after"]["telemetry_file"])):
        e_rec_um = 1e6 * np.abs(read_csv(Path(record))["e_m"])
        e_um = np.abs(series[f"/{run}/tracking/e"][1][:, 0])
        assert abs(e_um.max() - e_rec_um.max()) <= ENCODER_COUNT_UM, run
        assert static_component(rrd, f"/{run}/tracking/e", "SeriesLines:aggregation_policy")[0] == \
            [rr.components.AggregationPolicy.MinMax.value]


def test_the_viewer_opens_the_demo_recording_and_shows_every_panel(demo, tmp_path):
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
