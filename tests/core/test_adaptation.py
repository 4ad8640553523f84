"""Projection (eq. 29) and the velocity-free update (eq. 31)."""
import math

import numpy as np
import pytest

from arcdrive.service.law import Dcarc, DcarcConfig
from arcdrive.service.law.dcarc import THETA_MAX, THETA_MIN
from arcdrive.service.law.projection import project
from arcdrive.service.trajectory import Sine, TrajectorySample

T = 0.4e-3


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


def test_update_matches_direct_evaluation_of_eq_31():
    """Theta_i = theta_i + gamma_i (k1 int phi e + [phi e] - int phi' e), evaluated with 2001
    points of Simpson's rule, e linear over the sample and phi' by central differences of the
    exact phi_d."""
    law = Dcarc(DcarcConfig.dcarc1())
    traj = Sine(duration_s=5.0)
    t0 = 1.2345
    t1 = t0 + T
    e0, e1 = 3e-6, -2e-6
    theta = law.config.theta0
    phi0, phi1 = _phi_exact(law, traj, t0), _phi_exact(law, traj, t1)
    got = np.array(law.update(theta, list(phi0), e0, list(phi1), e1))

    ts = np.linspace(t0, t1, 2001)
    e = e0 + (e1 - e0) * (ts - t0) / T
    phi = np.array([_phi_exact(law, traj, t) for t in ts])
    dt = 1e-7
    phi_dot = np.array([(_phi_exact(law, traj, t + dt) - _phi_exact(law, traj, t - dt)) / (2 * dt) for t in ts])

    def simpson(f):
        h = ts[1] - ts[0]
        return h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum(axis=0) + 2 * f[2:-1:2].sum(axis=0))

    k1 = law.config.k1_per_s
    increment = k1 * simpson(phi * e[:, None]) + (phi1 * e1 - phi0 * e0) - simpson(phi_dot * e[:, None])
    expected = np.clip(np.array(theta) + np.array(law.config.gamma) * increment, THETA_MIN, THETA_MAX)
    change = np.abs(expected - np.array(theta))
    assert np.all(np.abs(got - expected) <= 1e-3 * change + 1e-13)
    assert change.max() > 1e-6   # the comparison is not between two unchanged vectors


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
    assert math.isclose(law.config.theta0[0], 0.05)
