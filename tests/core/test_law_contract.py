"""What the laws promise besides u: config checks that name the key, the parameter table the
loop and the composer read, the command's parts, extensions as columns, and the PID's sums.
Each case is one that a mutation of the law's source made pass unnoticed (make mutation)."""
import math

import pytest

from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.messages import BasisSpec
from arcdrive.service.law import Dcarc, DcarcConfig, Pid, PidConfig
from arcdrive.service.law.dcarc import GAMMA_DCARC1, GAMMA_DCARC2, THETA0, THETA_MAX, THETA_MIN
from arcdrive.service.law.regressor import parameter_names, phi_d
from arcdrive.service.trajectory import TrajectorySample

T = 0.4e-3
REF = TrajectorySample(0.25, 0.0123, 0.08, 1.5, False)


def _with(index, values, value):
    out = list(values)
    out[index] = value
    return tuple(out)


@pytest.mark.parametrize("changes, words", [
    ({"theta0": THETA0[:9]}, ["dcarc.theta0 has 9 entries", "10 are needed", "(1, 3, 5)"]),
    ({"theta_min": _with(2, THETA_MIN, THETA_MAX[2])}, ["theta_min[2] = 0.09", "below theta_max[2]"]),
    ({"theta0": _with(0, THETA0, 0.2)}, ["theta0[0] = 0.2 lies outside [0.01, 0.1"]),
    ({"gamma": _with(4, GAMMA_DCARC1, -1.0)}, ["gamma[4] = -1.0", "must be >= 0"]),
    ({"k1_per_s": 0.0}, ["k1_per_s and sample_period_s must be > 0"]),
    ({"sample_period_s": 0.0}, ["k1_per_s and sample_period_s must be > 0"]),
])
def test_dcarc_config_refuses_with_the_key_and_what_is_accepted(changes, words):
    with pytest.raises(ConfigError) as err:
        DcarcConfig(**changes)
    for w in words:
        assert w in str(err.value)
    assert str(err.value).startswith("dcarc")


def test_dcarc_config_accepts_the_edges_of_what_it_refuses():
    """theta0 on either bound, gamma = 0 and small positive k1 and T_s are all valid."""
    DcarcConfig(theta0=_with(0, _with(1, THETA0, THETA_MAX[1]), THETA_MIN[0]))
    DcarcConfig(gamma=(0.0,) * 10, k1_per_s=0.5, sample_period_s=1e-6)


def test_presets_keep_the_other_changes():
    one = DcarcConfig.dcarc1(k1_per_s=300.0)
    two = DcarcConfig.dcarc2(k1_per_s=250.0)
    assert (one.gamma, one.k1_per_s) == (GAMMA_DCARC1, 300.0)
    assert (two.gamma, two.k1_per_s) == (GAMMA_DCARC2, 250.0)


def test_parameter_names_and_units_of_the_paper_theta():
    from arcdrive.protocol.messages import PAPER_THETA
    assert parameter_names() == list(PAPER_THETA)        # one spelling of θ's units
    assert parameter_names() == [
        ("M", "V*s^2/m"), ("B", "V*s/m"), ("A_f", "V"), ("A_r1s", "V"), ("A_r1c", "V"),
        ("A_r3s", "V"), ("A_r3c", "V"), ("A_r5s", "V"), ("A_r5c", "V"), ("d_n", "V")]
    law = Dcarc()
    params = law.parameters(law.initial_state(0.0))
    assert [(p.name, p.unit, p.value, p.min, p.max) for p in params] == [
        (n, u, v, lo, hi) for (n, u), v, lo, hi in zip(parameter_names(), THETA0, THETA_MIN, THETA_MAX)]


def test_phi_d_follows_the_harmonics_it_is_given():
    phi = phi_d(0.0, 0.01, 0.0, 0.0, 0.06, (1, 2))
    w = 2 * math.pi / 0.06
    assert phi[3:7] == pytest.approx([-math.sin(w * 0.01), -math.cos(w * 0.01),
                                      -math.sin(2 * w * 0.01), -math.cos(2 * w * 0.01)], abs=1e-15)
    assert len(phi) == 8 and phi[-1] == 1.0


SPECS = (BasisSpec(EffectKind.TIME_PERIODIC, Term.SIN, 37.0, 0.01, -0.03, 0.03, 100.0),
         BasisSpec(EffectKind.FRICTION_ASYMMETRY, Term.ABS_VELOCITY, 0.0, 0.0, -0.1, 0.1, 10.0))


def test_extension_columns_enter_phi_with_their_sign_time_and_velocity():
    """u_a = -phi^T theta, and an extension adds theta_k phi_k to u_a, so its column is -phi_k,
    evaluated at the loop time and the desired velocity."""
    law = Dcarc(DcarcConfig(extensions=SPECS))
    phi = law.phi(REF)
    assert phi[10] == pytest.approx(-math.sin(2 * math.pi * 37.0 * REF.t_s), rel=1e-12)
    assert phi[11] == pytest.approx(-abs(REF.v_mps), rel=1e-12)
    state = law.initial_state(REF.y_m)
    _, cmd = law.step(state, REF.y_m, REF)
    without = Dcarc(DcarcConfig())
    _, cmd0 = without.step(without.initial_state(REF.y_m), REF.y_m, REF)
    assert cmd.u_a_V - cmd0.u_a_V == pytest.approx(0.01 * math.sin(2 * math.pi * 37.0 * REF.t_s), rel=1e-9)


def test_extending_twice_keeps_the_paper_theta_and_starts_each_extension_at_theta0():
    law = Dcarc()
    state = law.initial_state(0.0)._replace(theta=tuple(v + 0.001 for v in THETA0))
    law2, s2 = law.extended(SPECS, state)
    assert s2.theta == tuple(v + 0.001 for v in THETA0) + (0.01, 0.0)
    assert s2.e_prev_m is None and s2.phi_prev == ()
    law3, s3 = law2.extended(SPECS[1:], s2._replace(theta=s2.theta[:10] + (0.02, 0.05)))
    assert s3.theta == tuple(v + 0.001 for v in THETA0) + (0.0,)
    assert [p.name for p in law3.parameters(s3)][-1].startswith("x1_fa")
    assert law.initial_state(0.0).phi_prev == ()


def test_the_command_carries_its_parts():
    law = Dcarc()
    state = law.initial_state(0.0123)
    state, _ = law.step(state, 0.0123 + 1e-6, REF)
    _, cmd = law.step(state, 0.0123 + 3e-6, REF._replace(t_s=REF.t_s + T))
    assert cmd.u_V == cmd.u_a_V + cmd.u_s_V and cmd.u_s_V != 0.0 and cmd.u_a_V != 0.0
    pid = Pid()
    s = pid.initial_state(0.0)
    s, c = pid.step(s, 2e-6, REF._replace(y_m=0.0, v_mps=0.0))
    assert c.u_V == c.u_a_V + c.u_s_V and c.u_a_V != 0.0 and c.u_s_V != 0.0


@pytest.mark.parametrize("changes", [{"k_p_v_per_m": -1.0}, {"k_i_v_per_m_per_s": -1.0},
                                     {"k_d_v_per_m_s": -1.0}, {"sample_period_s": 0.0}])
def test_pid_config_refuses_negative_gains_and_a_zero_period(changes):
    with pytest.raises(ConfigError) as err:
        PidConfig(**changes)
    assert str(err.value) == "pid: gains must be >= 0 and sample_period_s > 0"


def test_pid_config_accepts_zero_gains_and_poles_keep_other_changes():
    PidConfig(k_p_v_per_m=0.0, k_i_v_per_m_per_s=0.0, k_d_v_per_m_s=0.0, sample_period_s=1e-6)
    assert PidConfig.from_poles(300.0) == PidConfig()          # poles at -300 for M = 0.02
    assert PidConfig.from_poles(300.0, sample_period_s=1e-3).sample_period_s == 1e-3
    assert Pid().config == PidConfig()
    with pytest.raises(ConfigError) as err:
        Pid().extended(SPECS, Pid().initial_state(0.0))
    assert str(err.value) == ("the PID adapts nothing, so it takes no law extensions; select "
                              "DCARC1 or DCARC2")


def test_pid_integral_is_the_trapezoid_sum_and_velocity_the_difference():
    pid = Pid(PidConfig(k_p_v_per_m=0.0, k_d_v_per_m_s=0.0, k_i_v_per_m_per_s=1.0, mass_ff=0.0,
                        viscous_ff=1.0, coulomb_ff=0.0))
    rest = TrajectorySample(0.0, 0.001, 0.0, 0.0, False)
    s = pid.initial_state(0.001)
    errors = [2e-6, 5e-6, 1e-6]
    y = [0.001 + e for e in errors]
    y_prev = 0.001
    integral = 0.0
    for k, yk in enumerate(y):
        s, c = pid.step(s, yk, rest)
        if k:
            integral += 0.5 * (errors[k] + errors[k - 1]) * T
        v = (yk - y_prev) / T
        y_prev = yk
        assert s.e_integral == pytest.approx(integral, rel=1e-12, abs=1e-30)
        assert c.u_a_V == pytest.approx(v, rel=1e-12)       # viscous_ff * measured velocity
        assert c.u_s_V == pytest.approx(-integral, rel=1e-12, abs=1e-30)
