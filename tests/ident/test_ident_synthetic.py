"""Synthetic stages with one undeclared effect each, at several values: the analyzer must name
the kind, find its parameter, and cut the residual; clean stages must show nothing."""
from __future__ import annotations

import pytest

from ident_cases import CASES

pytestmark = pytest.mark.slow

SMOOTH_COULOMB = "coulomb-asym-0.015"    # its own test below: the noise floor is close
EFFECT_CASES = [n for n, c in CASES.items() if c[1] is not None and n != SMOOTH_COULOMB]
# tolerance on the key parameter: 3 % as the identification's target, looser where the family's
# parameter trades off against the base model (velocity scale vs Coulomb/viscous)
TOLERANCE = {"period_m": 0.03, "frequency_hz": 0.03, "stiffness_per_m": 0.03, "viscous_asymmetry": 0.05,
             "velocity_scale_m_s": 0.5, "delay_s": 0.05, "coulomb_asymmetry": 0.1}


@pytest.mark.parametrize("name", [n for n, c in CASES.items() if c[1] is None])
def test_clean_stage_reports_no_effect(analysed, name):
    result = analysed(name)
    assert result.effects == (), [(e.kind, e.params) for e in result.effects]
    # and the base model recovers the simulated plant (M = 0.06, B = 0.25, A_f = 0.06)
    p = result.base.parameters
    assert p["mass"] == pytest.approx(0.06, rel=0.02)
    assert p["viscous"] == pytest.approx(0.25, rel=0.03)
    assert p["coulomb"] == pytest.approx(0.06, rel=0.03)
    assert p["ripple_1s"] == pytest.approx(0.02, abs=1e-3)


@pytest.mark.parametrize("name", EFFECT_CASES)
def test_undeclared_effect_is_named_and_measured(analysed, name):
    stage, kind, key, true = CASES[name]
    result = analysed(name)
    assert result.effects, "no effect found"
    first = result.effects[0]
    assert first.kind == kind, [(e.kind, e.params) for e in result.effects]
    assert first.params[key] == pytest.approx(true, rel=TOLERANCE.get(key, 0.03), abs=0.05 if key == "time_s" else 0)
    assert first.p_value < result.spec.alpha
    # the residual drops by at least 30 %, on the whole record and on the held-out part
    assert result.final.residual_rms <= 0.7 * result.base.residual_rms
    assert result.final_parts.holdout_rms <= 0.7 * result.base_parts.holdout_rms


@pytest.mark.parametrize("name", ["ripple-13.3mm", "vibration-7.3Hz"])
def test_periodic_amplitude_is_the_simulated_one(analysed, name):
    stage = CASES[name][0]
    amp = stage.pp_amp_v or stage.tp_amp_v
    assert analysed(name).effects[0].params["amplitude"] == pytest.approx(amp, rel=0.05)


def test_spring_centre_and_asymmetric_coulomb(analysed):
    spring = analysed("spring-0.2").effects[0].params
    assert spring["centre_m"] == pytest.approx(0.05, abs=0.002)
    asym = analysed("asym-0.08").effects[0].params
    assert asym["viscous_positive"] == pytest.approx(0.33, rel=0.03)
    assert asym["viscous_negative"] == pytest.approx(0.17, rel=0.05)
    assert asym["coulomb_positive"] == pytest.approx(0.07, rel=0.05)
    assert asym["coulomb_negative"] == pytest.approx(0.05, rel=0.05)


def test_parameter_step_says_which_parameter_and_how_much(analysed):
    mass = analysed("mass-step-6s").effects[0].params
    assert mass["parameter"] == "mass" and mass["change"] == pytest.approx(0.02, rel=0.05)
    offset = analysed("offset-step-9s").effects[0].params
    # the simulated force is -0.01 V, so the input needs +0.01 V after the step
    assert offset["parameter"] == "offset" and offset["change"] == pytest.approx(0.01, rel=0.05)


def test_a_smooth_coulomb_asymmetry_is_found_with_the_abs_sf_column(analysed):
    """Coulomb 0.09 V forward, 0.06 V backward with the smooth S_f: |S_f| is not constant, so it
    is not the offset; the family adds it and recovers the difference."""
    result = analysed(SMOOTH_COULOMB)
    first = result.effects[0]
    assert first.kind == "friction_asymmetry" and "friction_asymmetry_1.abs_coulomb" in first.columns
    assert first.params["coulomb_asymmetry"] == pytest.approx(0.015, rel=0.1)
    assert first.params["coulomb_positive"] == pytest.approx(0.09, rel=0.05)
    assert first.explained_fraction >= 0.3           # of the base residual energy
