"""Real measurements (EMPS ball-screw rig): reproduce the published reference identification,
then check what the analyzer finds beyond it against what the rig's README documents."""
from __future__ import annotations

import pytest

from arcdrive.clients.ident import evaluate_base

pytestmark = pytest.mark.slow

# Janot, Gautier & Brunot (2019), tests/data/emps/README.md
PUBLISHED = {"mass": 95.1089, "viscous": 203.5034, "coulomb": 20.3935, "offset": -3.1648}
SCREW_LEAD_M = 2.5e-3  # travel per motor turn


@pytest.mark.parametrize("name", list(PUBLISHED))
def test_base_fit_reproduces_the_published_parameters(emps_result, name):
    assert emps_result.base.parameters[name] == pytest.approx(PUBLISHED[name], rel=0.02)


def test_base_relative_error_is_the_published_one(emps_result, emps_pulses):
    assert 0.039 <= emps_result.base.relative_error <= 0.043  # published 4.08 %
    assert 0.057 <= evaluate_base(emps_result, emps_pulses) <= 0.063  # published 5.98 % on the pulses run


def test_largest_missing_effect_is_asymmetric_friction(emps_result):
    first = emps_result.effects[0]
    assert first.kind == "friction_asymmetry"
    p = first.params
    # the viscous friction moving backwards is well above the one moving forwards
    assert p["viscous_negative"] > 1.2 * p["viscous_positive"]
    assert first.explained_fraction > 0.2 and first.p_value < 1e-6


def test_finds_a_ripple_at_the_screw_lead(emps_result):
    periods = [e.params["period_m"] for e in emps_result.effects if e.kind == "position_periodic"]
    assert any(p == pytest.approx(SCREW_LEAD_M, rel=0.03) for p in periods), periods


def test_added_effects_lower_the_error_out_of_sample(emps_result):
    base, final = emps_result.base_parts, emps_result.final_parts
    assert final.holdout_relative_error < 0.8 * base.holdout_relative_error
    assert final.fit_relative_error < base.fit_relative_error
    assert emps_result.final.relative_error < emps_result.base.relative_error


def test_pulses_excite_a_lag_the_estimation_run_barely_shows(emps_result, emps_pulses):
    """The README's flexibility, which the pulses excite, has no family of its own in the
    catalogue; what the analyzer sees is a lag between the motor force and the load: an
    input delay, the largest effect on the pulses run and a minor one on the estimation run."""
    from arcdrive.clients.ident import analyze, load_model

    pulses = analyze(emps_pulses, load_model("emps"))
    first = pulses.effects[0]
    assert first.kind == "input_delay"
    assert 0.0002 < first.params["delay_s"] < 0.002
    est = [e for e in emps_result.effects if e.kind == "input_delay"]
    assert not est or est[0].explained_fraction < 0.5 * first.explained_fraction
    assert pulses.final_parts.holdout_relative_error < 0.5 * pulses.base_parts.holdout_relative_error


def test_final_model_also_generalizes_to_the_pulses_run(emps_result, emps_estimation, emps_pulses):
    from arcdrive.clients.ident import evaluate

    same = evaluate(emps_result, emps_estimation)  # rebuilt columns give back the fitted figures
    assert same["final_relative_error"] == pytest.approx(emps_result.final.relative_error, rel=1e-9)
    assert same["base_relative_error"] == pytest.approx(emps_result.base.relative_error, rel=1e-9)
    other = evaluate(emps_result, emps_pulses)  # parameters frozen from the estimation run
    assert other["final_relative_error"] < 0.8 * other["base_relative_error"]


def test_the_figures_the_readme_states_hold(emps_result):
    """Within 0.2 % of the published fit; held-out error 4.28 % -> 2.02 % (README)."""
    for name, value in PUBLISHED.items():
        assert emps_result.base.parameters[name] == pytest.approx(value, rel=0.002), name
    assert emps_result.base_parts.holdout_relative_error == pytest.approx(0.0428, abs=5e-4)
    assert emps_result.final_parts.holdout_relative_error == pytest.approx(0.0202, abs=5e-4)
    assert emps_result.prep.notes == ()          # a record in motion throughout: nothing left out
