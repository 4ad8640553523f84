"""Accepted effects as law extensions: the law's columns reproduce what the analyzer fitted."""
from __future__ import annotations

import math

import pytest

from arcdrive.clients.ident import law_extensions
from arcdrive.protocol import codec
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.messages import LawExtensions
from arcdrive.service.law.extensions import phi_k

pytestmark = pytest.mark.slow


def test_periodic_columns_reproduce_the_fitted_ripple(analysed):
    result = analysed("ripple-13.3mm")
    sin_b, cos_b = law_extensions(result).specs
    assert (sin_b.kind, sin_b.term, cos_b.term) == (EffectKind.POSITION_PERIODIC, Term.SIN, Term.COS)
    p = result.effects[0].params
    for y in (-0.1, 0.0123, 0.17):
        expected = p["amplitude"] * math.sin(2 * math.pi * y / p["period_m"] + p["phase_rad"])
        got = sin_b.theta0 * phi_k(sin_b, 0.0, y, 0.0) + cos_b.theta0 * phi_k(cos_b, 0.0, y, 0.0)
        assert got == pytest.approx(expected, abs=1e-12)
    assert sin_b.theta_max == pytest.approx(3 * p["amplitude"]) and sin_b.theta_min == -sin_b.theta_max
    assert sin_b.rate == pytest.approx(500.0 * (6 * p["amplitude"] / 0.14), rel=0.05)  # mean sin² ≈ 1/2
    codec.encode(LawExtensions(law_extensions(result).specs))   # the wire accepts them as they are


def test_spring_and_asymmetry_columns(analysed):
    (spring,) = law_extensions(analysed("spring-0.2")).specs
    assert spring.term is Term.POSITION and phi_k(spring, 0.0, 0.1, 0.0) == 0.1
    assert spring.theta0 == pytest.approx(0.2, rel=0.03)
    asym = law_extensions(analysed("asym-0.08")).specs[0]
    assert asym.term is Term.ABS_VELOCITY and phi_k(asym, 0.0, 0.0, -0.3) == 0.3
    assert asym.theta_max == pytest.approx(3 * abs(asym.theta0))


def test_a_delay_is_reported_as_not_a_law_column(analysed):
    law = law_extensions(analysed("delay-1.2ms"))
    assert law.specs == () and law.skipped and "not a regressor column" in law.skipped[0]
