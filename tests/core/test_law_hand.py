"""The control laws against values worked out by hand from the paper's equations."""
import math

import pytest

from arcdrive.service.law import Dcarc, DcarcConfig, Pid, PidConfig
from arcdrive.service.trajectory import TrajectorySample

T = 0.4e-3
# ||theta_max - theta_min|| for eq. (34), by hand: 1e-2 * [9, 20, 4, 14 x 6, 200]
THETA_RANGE_NORM = math.sqrt(0.09**2 + 0.20**2 + 0.04**2 + 6 * 0.14**2 + 2.0**2)


def _dcarc_expected(y, y_prev, ref, theta, k_s_branch):
    """u by eqs. (12), (20), (38) written out term by term."""
    w = 2 * math.pi / 0.06
    sf = 2 / math.pi * math.atan(1000 * ref.v_mps)
    sr = [math.sin(w * ref.y_m), math.cos(w * ref.y_m), math.sin(3 * w * ref.y_m), math.cos(3 * w * ref.y_m),
          math.sin(5 * w * ref.y_m), math.cos(5 * w * ref.y_m)]
    phi = [-ref.a_mps2, -ref.v_mps, -sf] + [-s for s in sr] + [1.0]
    u_a = -sum(f * t for f, t in zip(phi, theta))
    e = y - ref.y_m
    p = (y - y_prev) / T - ref.v_mps + 400 * e
    h = THETA_RANGE_NORM * math.sqrt(sum(f * f for f in phi)) + 0.1
    linear = 20 + h * h / (4 * 10)
    nonlinear = 30 + (2e5 * (abs(p) - 0.02) ** 2 if abs(p) > 0.02 else 0.0)
    branch = "linear" if linear >= nonlinear else ("k_p2" if abs(p) <= 0.02 else "nonlinear")
    if max(linear, nonlinear) > 40.0:         # our cap on k_s' (robust.py: up to two cycles of delay)
        branch = "cap"
    assert branch == k_s_branch   # each case exercises the branch it claims to
    return u_a - min(max(linear, nonlinear), 40.0) * p, e, p


@pytest.mark.parametrize("y, y_prev, ref, branch", [
    # at y_d = 0, 2 um off: S_r = [0, 1, 0, 1, 0, 1], |p| = 8e-4 < p0, so k_s' = k_p2 = 30
    (2e-6, 2e-6, TrajectorySample(0.0, 0.0, 0.0, 1.0, False), "k_p2"),
    # hard acceleration makes ||phi_d|| large: k_p1 + h^2 / (4 eps') exceeds k_p2
    (2e-6, 2e-6, TrajectorySample(0.0, 0.0, 0.0, 12.0, False), "linear"),
    # on y_d, moving 0.025 m/s faster than y_d': |p| = 0.025 > p0, k_s' = 30 + 2e5 (0.005)^2 = 35
    (0.01001, 0.01, TrajectorySample(1.0, 0.01001, 0.0, -0.5, False), "nonlinear"),
    # on y_d, 0.03 m/s fast: eq. (38) asks 30 + 2e5 (0.01)^2 = 50, beyond the cap of 40
    (0.010012, 0.01, TrajectorySample(1.0, 0.010012, 0.0, -0.5, False), "cap"),
    # 0.1 mm off and 0.05 m/s fast: eq. (38) asks 30 + 2e5 (0.07)^2 = 1010, beyond the cap
    (0.0101, 0.01, TrajectorySample(1.0, 0.01, 0.2, -0.5, False), "cap"),
])
def test_dcarc_first_sample_matches_hand(y, y_prev, ref, branch):
    law = Dcarc(DcarcConfig.dcarc1())
    state = law.initial_state(y_prev)
    _, cmd = law.step(state, y, ref)
    u, e, p = _dcarc_expected(y, y_prev, ref, law.config.theta0, branch)
    assert cmd.e_m == pytest.approx(e, abs=1e-15)
    assert cmd.p_mps == pytest.approx(p, rel=1e-12)
    assert cmd.u_V == pytest.approx(u, rel=1e-12)


def test_dcarc_uses_adapted_theta_in_u_a():
    law = Dcarc(DcarcConfig.dcarc1())
    theta = (0.06, 0.3, 0.07, 0.01, -0.02, 0.03, 0.0, -0.01, 0.02, 0.1)
    ref = TrajectorySample(0.0, 0.013, 0.1, 2.0, False)
    state = law.initial_state(0.013)._replace(theta=theta)
    _, cmd = law.step(state, 0.013, ref)
    w = 2 * math.pi / 0.06
    x = 0.013
    sr = [math.sin(w * x), math.cos(w * x), math.sin(3 * w * x), math.cos(3 * w * x), math.sin(5 * w * x), math.cos(5 * w * x)]
    # u_a = M yd'' + B yd' + A_f S_f(yd') + A_r^T S_r(yd) - d_n  (service/law/PAPER.md item 1)
    u_a = 0.06 * 2.0 + 0.3 * 0.1 + 0.07 * (2 / math.pi) * math.atan(100.0) + sum(a * s for a, s in zip(theta[3:9], sr)) - 0.1
    assert cmd.u_a_V == pytest.approx(u_a, rel=1e-12)


def test_pid_matches_eq_37_by_hand():
    law = Pid(PidConfig())
    ref0 = TrajectorySample(0.0, 0.0, 0.0, 0.0, False)
    ref1 = TrajectorySample(T, 1e-6, 5e-3, 3.0, False)
    s = law.initial_state(0.0)
    s, _ = law.step(s, 0.0, ref0)                   # e0 = 0
    _, cmd = law.step(s, 4e-6, ref1)                 # e1 = 3 um, y' = 4e-6 / T = 0.01 m/s
    v = 4e-6 / T
    e1 = 3e-6
    integral = 0.5 * (0.0 + e1) * T
    expected = (0.05 * 3.0 + 0.25 * v + 0.06 * (2 / math.pi) * math.atan(1000 * v)
                - 5.4e3 * e1 - 5.4e5 * integral - 18 * (v - 5e-3))
    assert cmd.u_V == pytest.approx(expected, rel=1e-12)


def test_pid_pole_placement_reproduces_paper_gains():
    c300 = PidConfig.from_poles(300, 0.02)
    c320 = PidConfig.from_poles(320, 0.02)
    assert (c300.k_p_v_per_m, c300.k_i_v_per_m_per_s, c300.k_d_v_per_m_s) == pytest.approx((5.4e3, 5.4e5, 18))
    assert (c320.k_p_v_per_m, c320.k_i_v_per_m_per_s, c320.k_d_v_per_m_s) == pytest.approx((6144, 655360, 19.2))


@pytest.mark.parametrize("make, k1", [(lambda: Dcarc(DcarcConfig.dcarc1()), 400.0), (lambda: Pid(PidConfig()), 0.0)])
def test_a_step_after_skipped_deadlines_differences_over_the_real_time(make, k1):
    """Moving at 0.2 m/s: 0.2 T of travel in one T_s, or 0.6 T in 3 T_s when told dt = 3 T_s,
    is the same measured velocity. (DCARC reports p = e' + k1 e, PID reports e'.)"""
    ref = TrajectorySample(0.0, 0.0, 0.1, 0.0, False)
    law = make()
    _, one = law.step(law.initial_state(0.0), 0.2 * T, ref)
    _, three = law.step(law.initial_state(0.0), 0.6 * T, ref, dt_s=3 * T)
    _, untold = law.step(law.initial_state(0.0), 0.6 * T, ref)
    e_dot = lambda c: c.p_mps - k1 * c.e_m
    assert e_dot(one) == pytest.approx(0.1, rel=1e-12)       # 0.2 m/s measured - 0.1 desired
    assert e_dot(three) == pytest.approx(0.1, rel=1e-12)
    assert e_dot(untold) == pytest.approx(0.5, rel=1e-12)    # the glitch dt_s exists to avoid
