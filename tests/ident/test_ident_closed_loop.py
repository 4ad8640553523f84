"""The analyzer on closed-loop recordings of the twin: DCARC1 with the paper's gains at
2.5 kHz, the 1 µm encoder on, the paper's sinusoid; each undeclared effect at several values
must come out as its kind with its parameter within 3 % and cut the residual by 30 % or more;
recordings with skipped cycles and with long rests are analyzed as they are."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("arcdrive.twin")

from arcdrive.clients.compose.simulate import run_closed_loop  # noqa: E402
from arcdrive.clients.ident import analyze, from_arrays  # noqa: E402
from arcdrive.service.law import Controller, make_law  # noqa: E402
from arcdrive.service.trajectory import Sine, Stroke, TrajectorySample  # noqa: E402
from arcdrive.twin import Stage, StageParams  # noqa: E402
from arcdrive.twin.config import effects_from_list, parse_effect_spec  # noqa: E402

pytestmark = pytest.mark.slow


class ThenRest:
    """A trajectory, then held at its end (as the daemon's segments end)."""

    def __init__(self, trajectory, end_s: float) -> None:
        self.trajectory, self.end_s = trajectory, end_s

    def sample(self, t_s: float) -> TrajectorySample:
        if t_s < self.end_s:
            return self.trajectory.sample(t_s)
        return TrajectorySample(t_s, self.trajectory.sample(self.end_s).y_m, 0.0, 0.0, True)


def record(effects: list[str], duration_s: float = 10.0, then_rest: bool = False):
    params = StageParams()
    assert params.options.encoder_resolution_m == 1e-6          # quantization on
    stage = Stage(params, effects_from_list([parse_effect_spec(s) for s in effects]))
    trajectory = Sine(duration_s=duration_s).checked(Stroke())
    if then_rest:
        sine_s = (math.pi / 2 + 12 * math.pi) / 4               # 9.82 s: ends at rest, y = 0.05
        trajectory = ThenRest(Sine(duration_s=sine_s).checked(Stroke()), sine_s)
    return run_closed_loop(Controller(make_law("DCARC1")), stage, trajectory, duration_s=duration_s)


@pytest.mark.parametrize("effect, kind, key, true", [
    ("position_periodic:period_m=0.007,amplitude_v=0.01", "position_periodic", "period_m", 0.007),
    ("position_periodic:period_m=0.0173,amplitude_v=0.01", "position_periodic", "period_m", 0.0173),
    ("position_periodic:period_m=0.0237,amplitude_v=0.015", "position_periodic", "period_m", 0.0237),
    ("time_periodic:frequency_hz=11,amplitude_v=0.01", "time_periodic", "frequency_hz", 11.0),
    ("time_periodic:frequency_hz=23,amplitude_v=0.01", "time_periodic", "frequency_hz", 23.0),
    ("time_periodic:frequency_hz=37,amplitude_v=0.01", "time_periodic", "frequency_hz", 37.0),
])
def test_each_family_at_several_values(effect, kind, key, true):
    run = record([effect])
    result = analyze(from_arrays(run.t_s, run.y_m, run.u_V, run.y_d_m))
    first = result.effects[0]
    assert first.kind == kind, [(e.kind, e.params) for e in result.effects]
    assert first.params[key] == pytest.approx(true, rel=0.03)
    assert first.explained_fraction >= 0.3


def test_a_recording_with_skipped_cycles_is_analyzed_as_it_is():
    run = record(["position_periodic:period_m=0.0173,amplitude_v=0.01"])
    rng = np.random.default_rng(7)
    keep = rng.random(run.t_s.size) > 0.02              # 2 % of the cycles skipped, at random
    keep[5000:5012] = False                             # and one run of 12
    result = analyze(from_arrays(run.t_s[keep], run.y_m[keep], run.u_V[keep], run.y_d_m[keep]))
    assert result.prep.filled == int((~keep[:np.flatnonzero(keep)[-1]]).sum())
    assert any("skipped cycles filled" in n for n in result.prep.notes)
    first = result.effects[0]
    assert first.kind == "position_periodic" and first.params["period_m"] == pytest.approx(0.0173, rel=0.03)


def test_a_recording_with_long_rests_is_fitted_on_the_motion():
    # 9.8 s of sinusoid, then 10 s held at rest (the README's `record` of a 20 s window)
    run = record(["position_periodic:period_m=0.0173,amplitude_v=0.01"], 20.0, then_rest=True)
    result = analyze(from_arrays(run.t_s, run.y_m, run.u_V, run.y_d_m))
    assert 8.0 < result.prep.rest_s < 11.0
    assert any("at rest" in n for n in result.prep.notes)
    assert any("holds no motion" in n for n in result.prep.notes)
    kinds = [e.kind for e in result.effects]
    assert "parameter_drift" not in kinds and kinds[0] == "position_periodic"
    # the held-out figures are computed on motion, not on a stage held by stiction
    assert result.base_parts.holdout_relative_error > 0.02


@pytest.mark.parametrize("effect, kind, key, true", [
    ("cable_spring:stiffness_v_per_m=0.3", "position_spring", "stiffness_per_m", 0.3),
    ("cable_spring:stiffness_v_per_m=0.8", "position_spring", "stiffness_per_m", 0.8),
    ("friction_asymmetry:viscous_delta_v_per_m_s=0.05", "friction_asymmetry", "viscous_asymmetry", 0.05),
    ("friction_asymmetry:viscous_delta_v_per_m_s=-0.08", "friction_asymmetry", "viscous_asymmetry", -0.08),
])
def test_spring_and_asymmetry_on_the_point_to_point_moves(effect, kind, key, true):
    """On a sinusoid a spring is a force periodic at its frequency; the paper's fast moves
    (0 -> +0.15 -> -0.15 -> 0 m, 1 m/s, 12 m/s², with rests) tell them apart."""
    from arcdrive.clients.compose.scenarios import paper_scenarios

    scenario = paper_scenarios()["p2p_fast"]
    stage = Stage(scenario.params, effects_from_list([parse_effect_spec(effect)]))
    run = run_closed_loop(Controller(make_law("DCARC1")), stage, scenario.trajectory)
    result = analyze(from_arrays(run.t_s, run.y_m, run.u_V, run.y_d_m))
    first = result.effects[0]
    assert first.kind == kind, [(e.kind, e.params) for e in result.effects]
    assert first.params[key] == pytest.approx(true, rel=0.03)
    assert first.explained_fraction >= 0.3
    assert result.prep.rest_s > 2.0             # the dwells were left out, and said so


def test_a_record_of_a_stage_that_never_moved_is_refused_by_name():
    """A disabled axis recorded for 20 s (the move refused): 0 m and 0 V in every row. The
    analyzer says so instead of fitting zeros (it printed a base model of 0 and nan %)."""
    from arcdrive.protocol.errors import AnalysisError

    t = np.arange(50_000) / 2500.0
    zeros = np.zeros_like(t)
    with pytest.raises(AnalysisError, match=r"the position is 0 m in every sample: the stage "
                                            r"never moved, so there is nothing to identify"):
        analyze(from_arrays(t, zeros, zeros, zeros))
