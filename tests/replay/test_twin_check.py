"""On arcdrive's own service: record the paper's sinusoid through the daemon's loop (lockstep,
in-process drive, fake clock: repeatable) against a twin with undeclared effects, build a twin
from that recording alone, replay it under the same daemon config's law and gains."""
from __future__ import annotations

import numpy as np
import pytest

from arcdrive.clients.compose.twin_check import check
from arcdrive.clients.ident import load, parse_columns
from arcdrive.twin.config import load_twin_config


@pytest.fixture(scope="module")
def checked(tmp_path_factory):
    return check(tmp_path_factory.mktemp("twin_check"))


def test_the_recording_is_the_daemons_telemetry(checked):
    rec = load(checked.recording, parse_columns("time=t_s,position=y_m,input=u_v,reference=y_d_m"))
    assert rec.sample_rate_hz == pytest.approx(2500.0)
    assert np.ptp(rec.reference_m) == pytest.approx(0.1, rel=1e-3)   # ±0.05 m sinusoid
    assert rec.filled is None                                          # lockstep: no skipped cycle


def test_the_twin_found_what_the_service_twin_had(checked):
    params, effects = load_twin_config(checked.twin)
    periods = [e.period_m for e in effects.additive if type(e).__name__ == "PositionPeriodic"]
    freqs = [e.frequency_hz for e in effects.additive if type(e).__name__ == "TimePeriodic"]
    assert any(p == pytest.approx(0.0237, rel=0.01) for p in periods), periods
    assert any(f == pytest.approx(37.0, rel=1e-3) for f in freqs), freqs
    # the twin's stiction (0.08 V above f_c = 0.06 V) found through the Stribeck family
    assert params.friction.stiction_v == pytest.approx(0.08, abs=0.01)
    assert params.friction.coulomb_v == pytest.approx(0.06, abs=0.005)


def test_the_replayed_tracking_error_is_the_recorded_one(checked):
    tw = checked.result.twin_figures
    rg = checked.result.rigid_figures
    # measured: correlation 0.903, L2[e] 0.802 µm replayed against 0.797 µm recorded
    assert tw.tracking_error_correlation >= 0.8
    assert tw.L2e_replayed_um == pytest.approx(tw.L2e_recorded_um, rel=0.2)
    # the rigid base fit does not predict it (correlation 0.28, L2[e] 0.43 µm)
    assert rg.tracking_error_correlation < 0.5
    assert abs(rg.L2e_replayed_um / rg.L2e_recorded_um - 1.0) > 0.2
