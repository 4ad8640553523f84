"""The base regressor of eq. (7) column by column, its units, and the scaled least squares:
each against a direct computation on a prepared synthetic recording (no search, no spectra)."""
from __future__ import annotations


import numpy as np
import pytest

from arcdrive.clients.ident import ModelSpec, from_arrays
from arcdrive.clients.ident.preprocess import prepare
from arcdrive.protocol import units
from arcdrive.protocol.messages import PAPER_THETA
from arcdrive.clients.ident.regress import (Design, base_design, coulomb_shape, lstsq,
                                            relative_error, rms, unit_of)

FS = 2500.0


@pytest.fixture(scope="module")
def prep():
    t = np.arange(int(4.0 * FS)) / FS
    y = 0.05 * np.sin(3.0 * t) + 0.01 * np.sin(11.0 * t)
    u = 0.3 * np.cos(3.0 * t)
    return prepare(from_arrays(t, y, u), ModelSpec())


def test_columns_are_the_prepared_signals_in_the_declared_order(prep):
    spec = ModelSpec()
    d = base_design(spec, prep)
    assert d.names == ("mass", "viscous", "coulomb", "ripple_1s", "ripple_1c", "ripple_3s",
                       "ripple_3c", "ripple_5s", "ripple_5c", "offset")
    assert d.units == ("V*s^2/m", "V*s/m", "V", "V", "V", "V", "V", "V", "V", "V")
    assert d.X.shape == (prep.n, 10)
    np.testing.assert_array_equal(d.X[:, 0], prep.a)
    np.testing.assert_array_equal(d.X[:, 1], prep.v)
    sf = (2.0 / np.pi) * np.arctan(1000.0 * prep.v_f)
    np.testing.assert_allclose(d.X[:, 2], prep.decimate(prep.lowpass(sf)), rtol=0, atol=1e-12)
    for j, (k, fn) in enumerate([(1, np.sin), (1, np.cos), (3, np.sin), (3, np.cos), (5, np.sin), (5, np.cos)]):
        col = prep.decimate(prep.lowpass(fn(2 * np.pi * k * prep.y_raw / 0.06)))
        np.testing.assert_allclose(d.X[:, 3 + j], col, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(d.X[:, 9], np.ones(prep.n))
    newtons = base_design(ModelSpec(input_unit="N"), prep)
    assert newtons.units == ("kg", "N·s/m", "N", "N", "N", "N", "N", "N", "N", "N")


def test_columns_follow_what_the_spec_switches_off_and_the_pitch_it_gives(prep):
    spec = ModelSpec(mass=False, viscous=True, coulomb="none", offset=False, ripple_harmonics=(2,),
                     ripple_pitch_m=0.025)
    d = base_design(spec, prep)
    assert d.names == ("viscous", "ripple_2s", "ripple_2c")
    np.testing.assert_allclose(d.X[:, 1], prep.decimate(prep.lowpass(np.sin(2 * np.pi * 2 * prep.y_raw / 0.025))),
                               rtol=0, atol=1e-12)
    only_mass = base_design(ModelSpec(viscous=False, coulomb="none", offset=False, ripple_harmonics=()), prep)
    assert only_mass.names == ("mass",)


def test_the_coulomb_shape_smooth_with_its_slope_or_a_sign():
    v = np.array([-0.01, -1e-4, 0.0, 2e-4, 0.03])
    np.testing.assert_allclose(coulomb_shape(ModelSpec(coulomb_slope_s_per_m=500.0), v),
                               (2 / np.pi) * np.arctan(500.0 * v), rtol=1e-15)
    np.testing.assert_array_equal(coulomb_shape(ModelSpec(coulomb="sign"), v), [-1, -1, 0, 1, 1])


def test_units_in_newtons_and_volts():
    n = ModelSpec(input_unit="N")
    assert [unit_of(n, p) for p in ("m/s^2", "m/s", "", "m", "s")] == ["kg", "N·s/m", "N", "N/m", "N/(s)"]
    v = ModelSpec()
    assert [unit_of(v, p) for p in ("m/s^2", "m/s", "", "m", "s")] == \
        [units.unit_of("mass_v_per_m_s2"), units.unit_of("viscous_v_per_m_s"), "V",
         units.unit_of("stiffness_v_per_m"), "V/(s)"]
    assert unit_of(v, "m/s^2") == dict(PAPER_THETA)["M"]      # θ_M spelled as the protocol spells it


def test_lstsq_recovers_parameters_of_columns_decades_apart_and_tolerates_a_zero_column():
    rng = np.random.default_rng(3)
    X = np.column_stack([1e-4 * rng.normal(size=300), 1e3 * rng.normal(size=300), np.ones(300),
                         np.zeros(300)])
    theta = np.array([250.0, -2e-3, 0.7, 0.0])
    np.testing.assert_allclose(lstsq(X, X @ theta), theta, rtol=1e-9, atol=1e-12)
    # scaling acts on the columns, so the answer is that of the unscaled problem
    y = X @ theta + rng.normal(size=300) * 0.01
    direct = np.linalg.lstsq(X[:, :3], y, rcond=None)[0]
    np.testing.assert_allclose(lstsq(X, y)[:3], direct, rtol=1e-8)
    assert lstsq(X, y)[3] == 0.0


def test_rms_relative_error_and_extend():
    assert rms(np.array([3.0, -4.0])) == pytest.approx(np.sqrt(12.5), rel=1e-15)
    assert relative_error(np.array([3.0, 4.0]), np.array([0.3, 0.4])) == pytest.approx(0.1, rel=1e-15)
    d = Design(("a",), ("V",), np.ones((4, 1)))
    e = d.extend(("b", "c"), ("V/(m)", "V"), np.arange(8.0).reshape(4, 2))
    assert e.names == ("a", "b", "c") and e.units == ("V", "V/(m)", "V")
    np.testing.assert_array_equal(e.X, np.column_stack([np.ones(4), np.arange(8.0).reshape(4, 2)]))
    assert d.names == ("a",) and d.X.shape == (4, 1)       # frozen: extend makes a new one
