"""Optional cross-check on the project's digital twin, in closed loop under DCARC1 on the
paper's sinusoid: the twin's friction has stiction above Coulomb (f_s = 0.08 V vs f_c = 0.06 V,
v_s = 5 mm/s) which eq. (7) does not declare, and an undeclared 7 mm ripple can be switched on.
Skipped where the twin or the closed-loop runner are not installed."""
from __future__ import annotations

import pytest

pytest.importorskip("arcdrive.twin")
pytest.importorskip("arcdrive.clients.compose.simulate")

from arcdrive.clients.compose.simulate import run_closed_loop  # noqa: E402
from arcdrive.clients.ident import analyze, from_arrays  # noqa: E402
from arcdrive.service.law import Controller, Dcarc, DcarcConfig  # noqa: E402
from arcdrive.service.trajectory import Sine, Stroke  # noqa: E402
from arcdrive.twin import PositionPeriodic, Stage, StageParams  # noqa: E402
from arcdrive.twin.effects import Effects  # noqa: E402

pytestmark = pytest.mark.slow


def _analyse(effects: Effects):
    params = StageParams()
    run = run_closed_loop(Controller(Dcarc(DcarcConfig.dcarc1())), Stage(params, effects),
                          Sine(duration_s=10.0).checked(Stroke()))
    return params, analyze(from_arrays(run.t_s, run.y_m, run.u_V, run.y_d_m))


def test_twin_base_fit_and_its_undeclared_stiction():
    params, result = _analyse(Effects())
    assert result.base.parameters["mass"] == pytest.approx(params.mass_v_per_m_s2, rel=0.05)
    kinds = [e.kind for e in result.effects]
    assert "stribeck" in kinds, kinds
    stribeck = result.effects[kinds.index("stribeck")].params
    assert stribeck["excess"] > 0  # friction above Coulomb at low speed
    # the scale found: 4.79 mm/s seen against the twin's 5 mm/s (the analyzer's shape is the
    # law's S_f(v) exp(-(v/v_s)^2), the twin's sgn(v) exp(-(v/v_s)^2)); held at 15 %, the demo's
    # run finds 5.4 mm/s (README)
    assert stribeck["velocity_scale_m_s"] == pytest.approx(params.friction.stribeck_velocity_m_s, rel=0.15)


def test_twin_undeclared_ripple_is_found():
    _, result = _analyse(Effects(additive=(PositionPeriodic(period_m=0.007, amplitude_v=0.01),)))
    first = result.effects[0]
    assert first.kind == "position_periodic"
    assert first.params["period_m"] == pytest.approx(0.007, rel=0.03)
    assert first.params["amplitude"] == pytest.approx(0.01, rel=0.1)
    assert result.final_parts.holdout_rms < 0.7 * result.base_parts.holdout_rms
