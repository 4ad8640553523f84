"""The operator's view: the .rrd that ``make demo`` leaves, opened in the real rerun viewer,
headless, with the blueprint the monitor ships. A picture, not only a file that verifies."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from arcdrive.clients.compose.demo import run_demo
from arcdrive.clients.monitor.blueprint import build_blueprint, view_names
from arcdrive.clients.monitor.sink import ESTIMATE_COLOR, TRUE_COLOR
from arcdrive.clients.recording import read_csv

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "clients"))
from viewer_rig import color_share, pixels, screenshot  # noqa: E402

pytestmark = pytest.mark.slow
SHOTS = Path("out/screenshots")  # kept for a person to look at


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    return run_demo(out, "lockstep", say=lambda text: None)  # real time faults on a loaded VM


def test_the_viewer_opens_the_demo_recording_and_shows_every_panel(demo, tmp_path):
    runs = [demo["telemetry_file"]] + ([demo["story"]["after"]["telemetry_file"]] if "story" in demo else [])
    end_s = max(float(read_csv(Path(f))["t_s"][-1]) for f in runs)  # the .rrd holds every run
    SHOTS.mkdir(parents=True, exist_ok=True)
    shot = screenshot(Path(demo["rrd_file"]), SHOTS / "demo_viewer.png", end_s)
    assert shot.returncode == 0, shot.log[-3000:]
    assert "panicked" not in shot.log, shot.log[-3000:]
    assert shot.listening and shot.listening <= {"127.0.0.1"}, shot.listening

    shown = {view.name: view for view in shot.state.views}
    expected = set(view_names(build_blueprint()))
    assert len(expected) == 18  # e, u, y, ripple at y; two box views, ten θ̂, the curve, events
    missing = expected - set(shown)
    assert not missing, f"panels of the blueprint not shown: {sorted(missing)}"
    for name in expected:
        assert shown[name].visible and not shown[name].reports, (name, shown[name].reports)

    rgb = pixels(shot.png)
    assert rgb.shape[0] >= 1000 and rgb.shape[1] >= 1700
    assert rgb.std() > 10, "the screenshot is blank"
    # the estimates and the twin's true values are drawn (orange and green lines)
    assert color_share(rgb, tuple(ESTIMATE_COLOR)) > 0.002
    assert color_share(rgb, tuple(TRUE_COLOR)) > 0.001
    # and no panel is empty: every tile of the plot area holds some drawing
    grey = np.abs(rgb - rgb.mean(axis=-1, keepdims=True)).max(axis=-1)
    coloured = grey > 40
    rows, cols = 4, 6
    h, w = coloured.shape[0] // rows, coloured.shape[1] // cols
    empty = [(r, c) for r in range(rows) for c in range(cols)
             if not coloured[r * h:(r + 1) * h, c * w:(c + 1) * w].any()]
    assert not empty, f"tiles of the screenshot with nothing drawn: {empty}"
