"""Projection (eq. 29) and the velocity-free update (eq. 31)."""

import numpy as np
import pytest

from arcdrive.service.law import Dcarc, DcarcConfig
from arcdrive.service.law.dcarc import THETA_MAX, THETA_MIN
from arcdrive.service.law.projection import project
from arcdrive.service.trajectory import Sine, TrajectorySample

T = 0.4e-3
RTOL_EQ31 = 1e-2        # see test_update_matches_direct_evaluation_of_eq_31


def test_projection_clips_at_both_bounds_and_passes_inside():
    lo, hi = [0.0, -1.0, 2.0], [1.0, 1.0, 3.0]
    assert project([1.5, -2.0, 2.5], lo, hi) == [1.0, -1.0, 2.5]
    assert project([1.0, -1.0, 3.0], lo, hi) == [1.0, -1.0, 3.0]


def test_update_pushed_past_max_lands_on_max_and_past_min_on_min():
    law = Dcarc(DcarcConfig.dcarc1())
    n = len(THETA_MIN)
    theta = tuple(THETA_MAX[i] - 1e-9 for i in range(n))
    phi = [1.0] * n
    # a large positive e drives every component up: all must stop exactly at theta_max
    up = law.update(theta, phi, 1e-3, phi, 1e-3)
    assert up == list(THETA_MAX)
    theta = tuple(THETA_MIN[i] + 1e-9 for i in range(n))
    down = law.update(theta, phi, -1e-3, phi, -1e-3)
    assert down == list(THETA_MIN)


def _phi_exact(law, traj, t):
    s = traj.sample(t)
    return np.array(law.phi(s))


def _direct_eq_31(law, traj, theta, t0, t1, e0, e1, points=2001):
    """theta + gamma (k1 int phi e + [phi e] - int phi' e) over [t0, t1], then eq. (29): Simpson's
    rule on ``points`` points, e linear over the span and phi' by central differences of the
    exact phi_d. Returns (projected theta, unprojected increment)."""
    ts = np.linspace(t0, t1, points)
    e = e0 + (e1 - e0) * (ts - t0) / (t1 - t0)
    phi = np.array([_phi_exact(law, traj, t) for t in ts])
    dt = 1e-7
    phi_dot = np.array([(_phi_exact(law, traj, t + dt) - _phi_exact(law, traj, t - dt)) / (2 * dt) for t in ts])

    def simpson(f):
        h = ts[1] - ts[0]
        return h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum(axis=0) + 2 * f[2:-1:2].sum(axis=0))

    k1 = law.config.k1_per_s
    phi0, phi1 = phi[0], phi[-1]
    increment = k1 * simpson(phi * e[:, None]) + (phi1 * e1 - phi0 * e0) - simpson(phi_dot * e[:, None])
    gamma = np.array(law.config.gamma)
    return np.clip(np.array(theta) + gamma * increment, THETA_MIN, THETA_MAX), gamma * increment


@pytest.mark.parametrize("samples", [1, 3, 7])
def test_update_matches_direct_evaluation_of_eq_31(samples):
    """One sample, and the span after skipped deadlines (``dt_s`` = 3 and 7 T_s, the path a
    loop takes after an overrun): the update equals eq. (31) integrated directly over the span
    to 1 % of the change, for every component. The law takes phi e by the trapezoid rule, whose
    error grows with the span squared times phi's curvature: at most 0.6 % here (the 5th
    ripple harmonic), while a law that ignored dt_s would be off by 7 % to 100 %."""
    law = Dcarc(DcarcConfig.dcarc1())
    traj = Sine(duration_s=5.0)
    t0 = 1.2345
    t1 = t0 + samples * T
    e0, e1 = 3e-6, 2.5e-6
    theta = law.config.theta0
    phi0, phi1 = _phi_exact(law, traj, t0), _phi_exact(law, traj, t1)
    dt_s = samples * T if samples > 1 else None
    got = np.array(law.update(theta, list(phi0), e0, list(phi1), e1, dt_s))
    expected, increment = _direct_eq_31(law, traj, theta, t0, t1, e0, e1)
    change = np.abs(expected - np.array(theta))
    assert np.all(np.abs(got - expected) <= RTOL_EQ31 * change + 1e-13)
    assert change.max() > 1e-6   # the comparison is not between two unchanged vectors
    # the k1 term is the one dt_s scales: it must carry weight in the mass component, or a
    # law that ignored dt_s could pass (k1 T int phi e vs the bracket terms)
    k1_term_mass = law.config.gamma[0] * law.config.k1_per_s * 0.5 * samples * T * (phi0[0] * e0 + phi1[0] * e1)
    assert abs(k1_term_mass) > 0.1 * abs(increment[0])


def test_step_after_skipped_deadlines_integrates_eq_31_over_the_whole_span():
    """``step(..., dt_s=3 T)``: theta_hat moves by eq. (31) over the 3 T_s since the last
    measurement, not by the one T_s a law that dropped dt_s would integrate."""
    law = Dcarc(DcarcConfig.dcarc1())
    traj = Sine(duration_s=5.0)
    t0, span = 1.2345, 3 * T
    r0, r1 = traj.sample(t0), traj.sample(t0 + span)
    e0, e1 = 3e-6, 2.5e-6
    state = law.initial_state(r0.y_m + e0)
    state, _ = law.step(state, r0.y_m + e0, r0)              # first sample: no update yet
    assert state.theta == law.config.theta0
    state, _ = law.step(state, r1.y_m + e1, r1, dt_s=span)
    expected, _ = _direct_eq_31(law, traj, law.config.theta0, t0, t0 + span, e0, e1)
    got = np.array(state.theta)
    change = np.abs(expected - np.array(law.config.theta0))
    assert np.all(np.abs(got - expected) <= RTOL_EQ31 * change + 1e-13)
    # what one T_s would have given differs by far more than the tolerance
    one_ts = np.array(law.update(law.config.theta0, law.phi(r0), e0, law.phi(r1), e1))
    assert abs(one_ts[0] - expected[0]) > 0.2 * change[0]


def test_estimates_never_use_the_measured_velocity():
    """Same e sequence, very different velocity differences (y_prev): same theta_hat."""
    law = Dcarc(DcarcConfig.dcarc1())
    ref0 = TrajectorySample(0.0, 0.01, 0.1, 1.0, False)
    ref1 = TrajectorySample(T, 0.01004, 0.1004, 1.0, False)
    a = law.initial_state(0.01)
    b = law.initial_state(0.0099)            # velocity estimate differs by 0.25 m/s
    a, _ = law.step(a, 0.01 + 2e-6, ref0)
    b, _ = law.step(b, 0.01 + 2e-6, ref0)
    a, cmd_a = law.step(a, 0.01004 - 1e-6, ref1)
    b, cmd_b = law.step(b, 0.01004 - 1e-6, ref1)
    assert a.theta == b.theta
    assert a.theta != law.config.theta0


def test_dcarc2_never_moves_ripple_weights():
    law = Dcarc(DcarcConfig.dcarc2())
    theta = law.config.theta0
    phi0 = [0.3] * 10
    phi1 = [0.4] * 10
    new = law.update(theta, phi0, 1e-5, phi1, 2e-5)
    assert new[3:9] == list(theta[3:9])
    assert new[0] != theta[0] and new[9] != theta[9]


def test_mass_estimate_rises_when_the_stage_lags_in_acceleration():
    """Sign check of tau = phi_d p: y_d'' > 0 and e < 0 (lagging) must raise M_hat."""
    law = Dcarc(DcarcConfig.dcarc1())
    phi = law.phi(TrajectorySample(0.0, 0.0, 0.0, 5.0, False))
    new = law.update(law.config.theta0, phi, -2e-6, phi, -3e-6)
    assert new[0] > law.config.theta0[0]
    # and leading (e > 0) lowers it by the same amount: the increment is linear in e
    lower = law.update(law.config.theta0, phi, 2e-6, phi, 3e-6)
    assert lower[0] < law.config.theta0[0]
    assert new[0] - law.config.theta0[0] == pytest.approx(law.config.theta0[0] - lower[0], rel=1e-9)
