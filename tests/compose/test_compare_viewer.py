"""Two runs, before and after, in one recording with the comparison blueprint, opened in the
real viewer headless: both runs' panels side by side and their tracking errors overlaid."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import rerun as rr

from arcdrive.clients.compose.truth import true_theta
from arcdrive.clients.monitor.blueprint import build_blueprint, view_names
from arcdrive.clients.monitor.sink import ESTIMATE_COLOR, RUN_TIMELINE, RerunSink
from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.messages import PAPER_THETA, Estimates, Telemetry, TelemetrySample, ThetaEntry
from arcdrive.twin.params import StageParams

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "clients"))
from viewer_rig import color_share, pixels, screenshot  # noqa: E402

pytestmark = pytest.mark.slow
SHOTS = Path("out/screenshots")
T_S = 0.4e-3


def _log_run(rec, run: str, error_um: float, truth: dict) -> float:
    sink = RerunSink(rec, run=run, truth=truth)
    for b in range(100):
        samples = []
        for c in range(50 * b, 50 * b + 50):
            t = c * T_S
            y_d = 0.05 * np.sin(4 * t)
            e = error_um * 1e-6 * np.sin(60 * t)
            samples.append(TelemetrySample(c, t, y_d, y_d + e, e, 0.1 * np.sin(4 * t), 0.0,
                                           SampleFlags.TRAJECTORY_ACTIVE))
        sink.telemetry([Telemetry(tuple(samples))])
        k = b / 100
        sink.estimates([Estimates(samples[-1].t_s, tuple(
            ThetaEntry(n, u, truth[n] * k, truth[n] - 0.1, truth[n] + 0.1) for n, u in PAPER_THETA))])
    sink.close()
    return samples[-1].t_s


def test_before_and_after_side_by_side(tmp_path):
    truth = true_theta(StageParams())
    blueprint = build_blueprint(runs=("before", "after"))
    rrd = tmp_path / "compare.rrd"
    rec = rr.RecordingStream("arcdrive_monitor")
    rec.save(str(rrd), default_blueprint=blueprint)
    end_s = _log_run(rec, "before", 4.0, truth)
    _log_run(rec, "after", 1.0, truth)
    rec.flush()
    rec.disconnect()

    SHOTS.mkdir(parents=True, exist_ok=True)
    shot = screenshot(rrd, SHOTS / "compare_viewer.png", end_s, size="2400x1300", timeline=RUN_TIMELINE)
    assert shot.returncode == 0 and "panicked" not in shot.log, shot.log[-3000:]
    shown = {v.name: v for v in shot.state.views}
    expected = set(view_names(blueprint))
    assert "tracking error e, before and after [µm]" in expected
    assert {"before: tracking error e [µm]", "after: tracking error e [µm]"} <= expected
    assert not expected - set(shown), sorted(expected - set(shown))
    assert all(not shown[n].reports for n in expected)
    rgb = pixels(shot.png)
    half = rgb.shape[1] // 2
    for side in (rgb[:, :half], rgb[:, half:]):  # each run's column draws its estimates
        assert color_share(side, tuple(ESTIMATE_COLOR)) > 0.001
