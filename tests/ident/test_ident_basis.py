"""Accepted effects as controller basis functions: they reproduce what the analyzer fitted."""
from __future__ import annotations

import math

import numpy as np
import pytest

from arcdrive.clients.ident import effect_basis
from arcdrive.clients.ident.basis import Trajectory

pytestmark = pytest.mark.slow


def test_periodic_basis_reproduces_the_fitted_ripple(analysed):
    result = analysed("ripple-13.3mm")
    (sin_b, cos_b) = effect_basis(result)
    p = result.effects[0].params
    for y in (-0.1, 0.0123, 0.17):
        expected = p["amplitude"] * math.sin(2 * math.pi * y / p["period_m"] + p["phase_rad"])
        assert sin_b.theta_fit * sin_b.fn(y, 0.0, 0.0) + cos_b.theta_fit * cos_b.fn(y, 0.0, 0.0) == pytest.approx(expected, abs=1e-12)
    assert sin_b.theta_min <= sin_b.theta_fit <= sin_b.theta_max
    assert sin_b.theta_max == pytest.approx(3 * p["amplitude"])


def test_spring_and_asymmetry_bases(analysed):
    (spring,) = effect_basis(analysed("spring-0.2"))
    assert spring.fn(0.1, 0.0, 0.0) == 0.1 and spring.theta_fit == pytest.approx(0.2, rel=0.03)
    asym = effect_basis(analysed("asym-0.08"))[0]
    assert asym.fn(0.0, -0.3, 0.0) == 0.3 and asym.theta_max == pytest.approx(3 * abs(asym.theta_fit))


def test_delay_basis_needs_the_trajectory_and_predicts_the_advance(analysed):
    result = analysed("delay-1.2ms")
    assert effect_basis(result)[0].values is None
    t = np.linspace(0.0, 2.0, 5001)
    y = 0.1 * t + 0.01 * np.sin(2 * np.pi * t)  # always moving forwards: no friction reversal
    v, a = np.gradient(y, t), np.gradient(np.gradient(y, t), t)
    (b,) = effect_basis(result, Trajectory(t, y, v, a))
    assert b.needs_trajectory and (b.theta_min, b.theta_fit) == (0.0, 1.0)
    # the advance is about delay × d/dt of the fitted model's input, by hand:
    p = result.final.parameters
    w = 2 * np.pi / 0.06
    u = p["mass"] * a + p["viscous"] * v + p["coulomb"] * (2 / np.pi) * np.arctan(1000 * v) + p["offset"]
    u = u + sum(p[f"ripple_{k}s"] * np.sin(k * w * y) + p[f"ripple_{k}c"] * np.cos(k * w * y) for k in (1, 3, 5))
    d = result.effects[0].params["delay_s"]
    inner = slice(200, -200)
    np.testing.assert_allclose(b.values[inner], d * np.gradient(u, t)[inner], rtol=0, atol=0.03 * np.ptp(d * np.gradient(u, t)))
