"""Hand-checkable pieces: differences, filters, the F-test, the spectra, the candidate score."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from arcdrive.clients.ident import ModelSpec, from_arrays
from arcdrive.clients.ident.candidate import State, rss_with
from arcdrive.clients.ident.preprocess import antialias, auto_decimation, central_differences, prepare
from arcdrive.clients.ident.regress import Design, relative_error
from arcdrive.clients.ident.spectrum import position_spectrum, time_spectrum
from arcdrive.clients.ident.stats import lag1_autocorrelation, nested_f_test


def test_central_differences_are_exact_on_a_parabola():
    dt = 0.01
    t = np.arange(20) * dt
    v, a = central_differences(3.0 * t**2 + 2.0 * t, dt)
    np.testing.assert_allclose(v[1:-1], 6.0 * t[1:-1] + 2.0, rtol=1e-10)
    np.testing.assert_allclose(a[1:-1], 6.0, rtol=1e-8)


@pytest.mark.parametrize("q", [2, 5, 10])
def test_antialias_has_unit_dc_gain_and_its_edge_at_0_8_nyquist(q):
    sos = antialias(q)
    w, h = signal.sosfreqz(sos, worN=np.pi * np.array([0.0, 0.4 / q, 0.8 / q, 1.2 / q]))
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-9)
    assert abs(h[1]) == pytest.approx(1.0, rel=0.006)  # inside the 0.05 dB ripple band
    assert abs(h[2]) == pytest.approx(1.0, rel=0.006)  # the ripple band's edge
    assert abs(h[3]) < 0.01


def test_auto_decimation_and_zoh_shift():
    assert auto_decimation(2500.0, 100.0) == 10 and auto_decimation(1000.0, 100.0) == 4
    fs = 2500.0
    t = np.arange(5000) / fs
    u = np.sin(2 * np.pi * 2.0 * t)
    rec = from_arrays(t, 0.01 * t, u)   # a stage in motion (a still one is refused)
    held = prepare(rec, ModelSpec(input_hold="zoh"))
    plain = prepare(rec, ModelSpec(input_hold="sample"))
    # half a sample later: u(t - T/2). Both went through the same filters (passband ripple
    # 0.6 % at most), so their difference is the shift alone, up to 1 % of it
    w = 2 * np.pi * 2.0
    inner = slice(20, -20)
    shift = np.sin(w * (held.t - 0.5 / fs)) - np.sin(w * held.t)
    np.testing.assert_allclose((held.u - plain.u)[inner], shift[inner], atol=0.01 * w * 0.5 / fs)
    np.testing.assert_allclose(plain.u[inner], np.sin(w * plain.t[inner]), rtol=0, atol=0.006)


def test_f_test_matches_a_hand_calculation():
    rng = np.random.default_rng(0)
    white = rng.normal(size=4000)
    assert abs(lag1_autocorrelation(white)) < 0.05
    # white residual: n_eff ≈ n; F = ((10 - 8)/2) / (8 / (100 - 3 - 2)) = 11.875
    sig = nested_f_test(10.0, 8.0, 100, 3, 2, np.array([1.0, -1.0] * 50), m_search=1)
    assert sig.rho == 0.0 and sig.n_eff == 100.0
    assert sig.f_stat == pytest.approx(11.875)
    from scipy import stats

    assert sig.p_raw == pytest.approx(stats.f.sf(11.875, 2, 95))
    # Bonferroni over 40 candidates
    assert nested_f_test(10.0, 8.0, 100, 3, 2, np.array([1.0, -1.0] * 50), 40).p_value == pytest.approx(40 * sig.p_raw)
    # an AR(1) residual with ρ = 0.5 counts as n (1 - 0.5)/(1 + 0.5) = n/3 samples
    e = np.zeros(20000)
    for i in range(1, e.size):
        e[i] = 0.5 * e[i - 1] + rng.normal()
    ar = nested_f_test(10.0, 8.0, 20000, 3, 2, e, 1)
    assert ar.n_eff == pytest.approx(20000 / 3, rel=0.05)
    assert ar.f_stat == pytest.approx(((2.0 / 2) / (8.0 / 19995)) * ar.n_eff / 20000)


def test_candidate_score_equals_a_direct_refit():
    rng = np.random.default_rng(1)
    n = 500
    X = np.column_stack([np.ones(n), rng.normal(size=n)])
    c = rng.normal(size=(n, 2))
    y = X @ [1.0, 2.0] + c @ [0.5, -0.3] + 0.1 * rng.normal(size=n)
    fit = np.arange(n) < 350
    state = State.make(Design(("a", "b"), ("", ""), X), y, fit)
    full = np.column_stack([X, c])[fit]
    theta, *_ = np.linalg.lstsq(full, y[fit], rcond=None)
    assert rss_with(state, c) == pytest.approx(float(np.sum((y[fit] - full @ theta) ** 2)), rel=1e-9)
    assert relative_error(np.array([3.0, 4.0]), np.array([0.3, 0.4])) == pytest.approx(0.1)


def test_spectra_show_a_sinusoid_at_its_period_and_amplitude():
    t = np.arange(20000) / 500.0
    y = 0.2 * np.sin(2 * np.pi * 0.13 * t)
    r = 0.01 * np.sin(2 * np.pi * y / 0.007) + 0.004 * np.sin(2 * np.pi * 11.0 * t)
    (f, a), = position_spectrum(y, r).peaks(1, f_lo=1.0)
    assert 1.0 / f == pytest.approx(0.007, rel=0.01) and a == pytest.approx(0.01, rel=0.15)
    (f, a), = time_spectrum(r - 0.01 * np.sin(2 * np.pi * y / 0.007), 500.0).peaks(1, f_lo=0.5)
    assert f == pytest.approx(11.0, rel=0.005) and a == pytest.approx(0.004, rel=0.05)


@pytest.mark.parametrize("rho_true", [0.0, 0.5, 0.8])
def test_f_test_p_and_dof_match_scipy_for_an_ar1_residual(rho_true):
    """A real nested fit whose residual is AR(1): the statistic, its degrees of freedom and p
    equal scipy's F distribution evaluated on n_eff = n (1 - ρ)/(1 + ρ), with ρ the residual's
    own lag-1 autocorrelation. With ρ = 0.8 the dof (n_eff - p - q ≈ 85) are a ninth of
    n - p - q, and p taken on n - p - q would be 40 % to 60 % lower here (on the EMPS
    records, where F is large, orders of magnitude)."""
    from scipy import stats

    rng = np.random.default_rng(7)
    n, p, q = 800, 3, 2
    noise = np.zeros(n)
    for i in range(1, n):
        noise[i] = rho_true * noise[i - 1] + rng.normal()
    t = np.arange(n)
    X0 = np.column_stack([np.ones(n), t / n, rng.normal(size=n)])
    extra = np.column_stack([np.sin(2 * np.pi * t / 97), np.cos(2 * np.pi * t / 97)])
    y = X0 @ [1.0, -0.5, 0.3] + extra @ [0.5, 0.25] * noise.std() + noise
    X1 = np.column_stack([X0, extra])
    r0 = y - X0 @ np.linalg.lstsq(X0, y, rcond=None)[0]
    r1 = y - X1 @ np.linalg.lstsq(X1, y, rcond=None)[0]
    rss0, rss1 = float(r0 @ r0), float(r1 @ r1)
    sig = nested_f_test(rss0, rss1, n, p, q, r1, m_search=5)

    d = r1 - r1.mean()
    rho = max(float(d[1:] @ d[:-1] / (d @ d)), 0.0)
    n_eff = n * (1 - rho) / (1 + rho)
    f_stat = ((rss0 - rss1) / q) / (rss1 / (n - p - q)) * n_eff / n
    assert sig.rho == pytest.approx(rho, rel=1e-12, abs=1e-15)
    assert sig.n_eff == pytest.approx(n_eff, rel=1e-12)
    assert sig.dof == pytest.approx(n_eff - p - q, rel=1e-12)
    assert sig.f_stat == pytest.approx(f_stat, rel=1e-12)
    expected_p = stats.f.sf(f_stat, q, n_eff - p - q)
    assert sig.p_raw == pytest.approx(expected_p, rel=1e-9)
    assert sig.p_value == pytest.approx(min(1.0, 5 * expected_p), rel=1e-9)
    assert 1e-30 < expected_p < 0.01             # significant, and no underflow
    if rho_true >= 0.5:
        # the AR(1) correction is seen: ρ estimated near the truth, and dof taken from n
        # instead of n_eff would give a p 40 % (ρ = 0.8) to 60 % (ρ = 0.5) lower
        assert rho == pytest.approx(rho_true, abs=0.08)
        assert stats.f.sf(f_stat, q, n - p - q) < 0.7 * expected_p


def test_f_test_edges_say_significant_or_not_and_never_divide_by_zero():
    white = np.array([1.0, -1.0] * 50)
    exact = nested_f_test(10.0, 0.0, 100, 3, 2, white, m_search=7)          # rss1 = 0 < rss0
    assert (exact.f_stat, exact.p_raw, exact.p_value) == (float("inf"), 0.0, 0.0)
    for rss0, rss1 in ((8.0, 8.0), (8.0, 9.0)):                              # no improvement
        worse = nested_f_test(rss0, rss1, 100, 3, 2, white, m_search=7)
        assert (worse.f_stat, worse.p_raw, worse.p_value) == (0.0, 1.0, 1.0)
    both_zero = nested_f_test(0.0, 0.0, 100, 3, 2, white, m_search=7)
    assert (both_zero.f_stat, both_zero.p_raw) == (0.0, 1.0)
    # n_eff - p - q = 0.5 < 1: too few independent samples to say anything
    few = nested_f_test(10.0, 8.0, 5, 3, 1, np.array([1.0, 2.0, 3.0, 2.0, 1.0]), m_search=1)
    assert 0.0 < few.dof < 1.0 and (few.f_stat, few.p_raw) == (0.0, 1.0)
    few_small = nested_f_test(2.0, 0.5, 5, 3, 1, np.array([1.0, 2.0, 3.0, 2.0, 1.0]), m_search=1)
    assert (few_small.f_stat, few_small.p_raw) == (0.0, 1.0)         # not "exact" for rss1 < 1
    # the test is the same in any unit of the residual (rss scaled by 1e-6)
    a = nested_f_test(10.0, 8.0, 100, 3, 2, white, 1)
    b = nested_f_test(10.0e-6, 8.0e-6, 100, 3, 2, white * 1e-3, 1)
    assert (b.f_stat, b.p_raw, b.rho) == pytest.approx((a.f_stat, a.p_raw, a.rho), rel=1e-12)
    assert nested_f_test(10.0, 8.0, 6, 3, 2, white[:6], 1).dof == 1.0       # dof = 1 is enough
    assert nested_f_test(10.0, 8.0, 6, 3, 2, white[:6], 1).f_stat > 0.0
    # Bonferroni never above 1
    weak = nested_f_test(10.0, 9.9, 100, 3, 2, white, m_search=50)
    assert weak.p_raw * 50 > 1.0 and weak.p_value == 1.0


def test_lag1_autocorrelation_is_of_the_demeaned_residual_and_clipped_in_the_test():
    rng = np.random.default_rng(5)
    r = rng.normal(size=5000)
    assert lag1_autocorrelation(r + 3.0) == pytest.approx(lag1_autocorrelation(r), abs=1e-12)
    assert abs(lag1_autocorrelation(r + 3.0)) < 0.05                 # the offset is no correlation
    assert lag1_autocorrelation(np.full(10, 2.0)) == 0.0             # no variance, no correlation
    assert lag1_autocorrelation(1e-3 * r) == pytest.approx(lag1_autocorrelation(r), rel=1e-9)
    ramp = np.linspace(-1.0, 1.0, 1000)                               # rho close to 1
    sig = nested_f_test(10.0, 8.0, 1000, 3, 2, ramp, 1)
    assert lag1_autocorrelation(ramp) > 0.995 and sig.rho == 0.995
    assert sig.n_eff == pytest.approx(1000 * 0.005 / 1.995)
