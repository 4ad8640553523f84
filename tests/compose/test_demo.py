"""The main job end to end: twin and daemon as processes over zenoh on loopback, a client that
records, monitors and commands; lockstep, so the sinusoid's indices repeat the in-process run."""
import os

import psutil
import pytest

from arcdrive.clients.compose.demo import run_demo
from arcdrive.clients.compose.simulate import run_closed_loop
from arcdrive.service.law import Controller, make_law
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage

pytestmark = pytest.mark.slow


def test_demo_tracks_reports_and_cleans_up(tmp_path):
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    result = run_demo(tmp_path, "lockstep", sine_duration_s=3.0, say=lambda text: None)
    left = [p for p in psutil.Process().children(recursive=True) if p.pid not in before]
    assert not left, f"demo left processes running: {left}"

    ref = run_closed_loop(Controller(make_law("DCARC1")), Stage(), Sine(duration_s=3.0)).indices()
    sine = result["sine"]
    assert sine["samples"] == pytest.approx(3.0 / 0.4e-3, abs=2)
    for key in ("L2e_um", "e_M_um", "L2u_V"):
        assert sine[key] == pytest.approx(getattr(ref, key), rel=0.05)
    p2p = result["p2p"]
    assert p2p is not None and p2p["e_M_um"] < 20 and p2p["e_rest_um"] <= 2.0
    assert result["p2p_report"]["completed"] and result["sine_report"]["completed"]
    assert result["recorded"]["gaps"] == 0 and result["monitor_samples"] >= result["recorded"]["samples"]
    for key in ("telemetry_file", "estimates_file", "rrd_file"):
        assert os.path.getsize(result[key]) > 10_000
    assert result["loop"]["cycles"] > 3.0 / 0.4e-3
