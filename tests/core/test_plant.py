"""The twin's physics: stiction, friction, ripple, integration, encoder and options."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from arcdrive.twin import (
    CableSpring, Effects, FrictionAsymmetry, FrictionParams, PayloadStep, RippleParams, Stage, StageParams,
    TimePeriodic, TwinOptions, advance, initial_state)
from arcdrive.twin.plant import PlantState
from arcdrive.twin.encoder import quantize
from arcdrive.twin.plant import applied_force_V, ripple_terms

NO_RIPPLE = RippleParams(harmonics=())
T = 0.4e-3
# Through a stop or a breakaway, one RK4 step spans what is left of the sample, and the Stribeck
# dip (v_s = 5 mm/s) lies inside it: the twin then holds the solver's position to 1e-8 m (at
# most 8.8e-9 m seen, 1/100 of an encoder count), not the 1e-12 m of smooth sliding. A twin
# that ended the sample at the stop instead is micrometres off.
EVENT_TOL_M, EVENT_TOL_MPS = 2e-8, 2e-6


def _flat(**opts):
    return StageParams(ripple=NO_RIPPLE, options=TwinOptions(**opts))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_stiction_holds_below_fs_and_breaks_away_above(sign):
    p = _flat()
    fs = p.friction.stiction_v
    s = initial_state(0.01)
    for _ in range(2000):
        s = advance(s, sign * (fs - 1e-4), p)
    assert s.x_m == 0.01 and s.v_mps == 0.0
    for _ in range(50):
        s = advance(s, sign * (fs + 1e-3), p)
    assert sign * (s.x_m - 0.01) > 0 and sign * s.v_mps > 0


def _friction(v, fr):
    return fr.viscous_v_per_m_s * v + math.copysign(
        fr.coulomb_v + (fr.stiction_v - fr.coulomb_v) * math.exp(-abs(v / fr.stribeck_velocity_m_s) ** fr.stribeck_exponent), v)


def test_free_deceleration_matches_friction_and_stops_for_good():
    p = _flat()
    fr, m = p.friction, p.mass_v_per_m_s2
    v0 = 0.05
    s = initial_state(0.0)._replace(v_mps=v0)
    xs, vs = [0.0], [v0]
    for _ in range(200):
        s = advance(s, 0.0, p)
        xs.append(s.x_m)
        vs.append(s.v_mps)
    # reference: the same ODE by an adaptive high-accuracy solver, until v = 0
    stop = lambda t, y: y[1]
    stop.terminal, stop.direction = True, -1
    ref = solve_ivp(lambda t, y: [y[1], -_friction(y[1], fr) / m], (0, 1), [0.0, v0], events=stop,
                    rtol=1e-12, atol=1e-15, dense_output=True)
    t_stop = ref.t_events[0][0]
    k_stop = int(t_stop / T)
    for k in range(1, k_stop):
        xr, vr = ref.sol(k * T)
        assert xs[k] == pytest.approx(xr, abs=1e-12)
        assert vs[k] == pytest.approx(vr, abs=1e-9)
    assert xs[-1] == pytest.approx(ref.y_events[0][0][0], abs=1e-12)   # stopping distance
    assert vs[-1] == 0.0 and xs[-1] == xs[k_stop + 2]                   # and stays stuck
    # initial deceleration is the friction force over the mass
    assert (vs[1] - vs[0]) / T == pytest.approx(-_friction(v0, fr) / m, rel=1e-2)


def test_ripple_has_period_P_and_the_declared_harmonics():
    p = StageParams()
    terms = ripple_terms(p)
    xs = np.linspace(-0.2, 0.2, 97)
    for x in xs:
        f = applied_force_V(x, 0.0, 0.0, 0.0, terms, Effects())
        assert applied_force_V(x + 0.06, 0.0, 0.0, 0.0, terms, Effects()) == pytest.approx(f, abs=1e-12)
    # the 1st-harmonic sine weight, recovered by projection over one pitch
    grid = np.linspace(0, 0.06, 600, endpoint=False)
    f = np.array([-applied_force_V(x, 0, 0, 0, terms, Effects()) for x in grid])
    a1 = 2 * np.mean(f * np.sin(2 * np.pi * grid / 0.06))
    a2 = 2 * np.mean(f * np.sin(4 * np.pi * grid / 0.06))
    assert a1 == pytest.approx(0.025, abs=1e-9) and abs(a2) < 1e-9


def test_one_sample_matches_a_fine_reference_with_ripple():
    p = StageParams()
    terms = ripple_terms(p)
    fr, m = p.friction, p.mass_v_per_m_s2

    def rhs(t, y):
        return [y[1], (applied_force_V(y[0], y[1], t, 0.3, terms, Effects()) - _friction(y[1], fr)) / m]

    s = initial_state(0.0123)._replace(v_mps=0.4)
    ref = solve_ivp(rhs, (0, T), [0.0123, 0.4], rtol=1e-12, atol=1e-15)
    s1 = advance(s, 0.3, p)
    assert s1.x_m == pytest.approx(ref.y[0, -1], abs=1e-13)
    assert s1.v_mps == pytest.approx(ref.y[1, -1], abs=1e-10)


def test_encoder_reports_whole_micrometres():
    assert quantize(1.4999e-6, 1e-6) == pytest.approx(1e-6)
    assert quantize(1.5001e-6, 1e-6) == pytest.approx(2e-6)
    assert quantize(-0.4e-6, 1e-6) == 0.0
    stage = Stage(StageParams())
    readings = [stage.step(0.2) for _ in range(500)]
    counts = np.array(readings) / 1e-6
    assert np.allclose(counts, np.round(counts), atol=1e-6)
    assert len(set(readings)) > 10


def test_noise_is_deterministic_for_a_seed():
    def run(seed):
        st = Stage(StageParams(options=TwinOptions(noise_std_m=2e-6, seed=seed)))
        return [st.step(0.0) for _ in range(300)]
    assert run(7) == run(7)
    assert run(7) != run(8)
    assert np.std(run(7)) > 1e-6


def test_input_saturation_limits_the_applied_force():
    a = Stage(_flat(input_limit_v=0.5))
    b = Stage(_flat())
    for _ in range(100):
        a.step(5.0)
        b.step(0.5)
    assert a.state.x_m == b.state.x_m


def test_computation_delay_applies_each_command_one_sample_late():
    delayed = Stage(_flat(computation_delay_samples=1))
    direct = Stage(_flat())
    cmds = [0.0] + [0.3 * math.sin(k / 10) + 0.2 for k in range(300)]
    for k in range(1, len(cmds)):
        delayed.step(cmds[k])
        direct.step(cmds[k - 1])
    assert delayed.state.x_m == pytest.approx(direct.state.x_m, abs=1e-15)


def test_current_loop_lag_follows_first_order_response():
    tau = 2e-3
    st = Stage(_flat(current_loop_tau_s=tau))
    for _ in range(10):
        st.step(1.0)
    assert st.state.force_V == pytest.approx(1.0 - math.exp(-10 * T / tau), rel=1e-12)


def test_hard_stroke_limit_stops_the_stage():
    st = Stage(_flat(), x0_m=0.19)
    for _ in range(2000):
        st.step(2.0)
    assert st.state.x_m == 0.2 and st.state.v_mps == 0.0


def test_undeclared_effects_change_the_motion():
    spring = Effects(additive=(CableSpring(stiffness_v_per_m=2.0, centre_m=0.0),))
    st = Stage(_flat(), spring, x0_m=0.1)                     # spring force 0.2 V > f_s
    st.step(0.0)
    assert st.state.v_mps < 0
    tp = Effects(additive=(TimePeriodic(frequency_hz=37.0, amplitude_v=0.5),))
    a, b = Stage(_flat(), tp), Stage(_flat())
    for _ in range(200):
        a.step(0.0)
        b.step(0.0)
    assert a.state.x_m != 0.0 and b.state.x_m == 0.0


def test_asymmetric_friction_breaks_away_at_different_levels():
    asym = Effects(friction_asymmetry=FrictionAsymmetry(coulomb_delta_v=0.02))
    fs = FrictionParams().stiction_v
    for u, moves in ((fs + 0.01, False), (-(fs + 0.01), True)):   # + side needs fs + 0.02
        st = Stage(_flat(), asym)
        for _ in range(50):
            st.step(u)
        assert (st.state.x_m != 0.0) == moves


def test_payload_step_changes_the_mass_at_its_time():
    step = Effects(payload_steps=(PayloadStep(time_s=0.04, mass_delta_v_per_m_s2=0.06),))
    a, b = Stage(_flat(), step), Stage(_flat())
    for _ in range(100):       # 0.04 s: same as without
        a.step(0.5)
        b.step(0.5)
    assert a.state.x_m == b.state.x_m
    va0, vb0 = a.state.v_mps, b.state.v_mps
    a.step(0.5)
    b.step(0.5)
    assert (a.state.v_mps - va0) == pytest.approx((b.state.v_mps - vb0) / 2, rel=1e-3)


def _reference_motion(p, effects, x0, v0, u, t_end):
    """The stage under a constant ``u`` by an adaptive high-accuracy solver, segment by segment:
    each sliding segment with its direction fixed, ended by the event v = 0, after which the
    stiction law decides (stuck while |net applied force| <= f_s, else away along the force).
    Written from eqs. (1)-(4) alone (none of the plant's helpers), so a fault in them cannot
    hide in the reference too. Returns (t -> (x, v), the times of each stop)."""
    fr, m = p.friction, p.mass_v_per_m_s2
    asym = effects.friction_asymmetry

    def applied(x, v, t):
        return u - p.ripple.force_V(x) + sum(e.force_V(x, v, t) for e in effects.additive)

    def levels(d):
        b, fc, fs = fr.viscous_v_per_m_s, fr.coulomb_v, fr.stiction_v
        if asym is not None:
            b, fc, fs = b + d * asym.viscous_delta_v_per_m_s, fc + d * asym.coulomb_delta_v, fs + d * asym.coulomb_delta_v
        return b, fc, fs

    segments, t, x, v = [], 0.0, x0, v0
    while t < t_end:
        if v == 0.0:
            f = applied(x, 0.0, t)
            direction = 1.0 if f > 0.0 else -1.0
            if abs(f) <= levels(direction)[2]:
                segments.append((t, t_end, lambda tt, x=x: (x, 0.0)))     # stuck for good: u is constant
                break
        else:
            direction = 1.0 if v > 0.0 else -1.0
        b, fc, fs = levels(direction)

        def rhs(tt, y, d=direction, b=b, fc=fc, fs=fs):
            stribeck = fc + (fs - fc) * math.exp(-abs(y[1] / fr.stribeck_velocity_m_s) ** fr.stribeck_exponent)
            return [y[1], (applied(y[0], y[1], tt) - b * y[1] - d * stribeck) / m]

        stop = lambda tt, y: y[1]
        stop.terminal, stop.direction = True, -direction
        sol = solve_ivp(rhs, (t, t_end), [x, v], events=stop, rtol=1e-12, atol=1e-15,
                        dense_output=True, first_step=1e-9)
        segments.append((t, sol.t[-1], lambda tt, sol=sol: tuple(sol.sol(tt))))
        if sol.status != 1:
            break
        x, v, t = sol.y_events[0][0][0], 0.0, sol.t_events[0][0]

    def at(tt):
        for a, b, f in segments:
            if a <= tt <= b:
                return f(tt)
        raise AssertionError(tt)
    return at, [s[0] for s in segments[1:]]


PUMP = Effects(additive=(TimePeriodic(frequency_hz=150.0, amplitude_v=0.3, phase_rad=1.0),))


@pytest.mark.parametrize("x0, v0, u, effects", [
    (0.0123, 0.02, -1.0, Effects()),   # reversal: stops within the 3rd sample, away backwards at once
    (-0.031, -0.015, 0.6, Effects()),  # the same towards +x, a weaker force
    (0.02, 0.01, -0.05, Effects()),    # below f_s alone, above it with the ripple at x: a slow reversal
    (0.0123, 0.02, -1.0, PUMP),        # with a force that changes within the sample
])
def test_forced_reversal_matches_solve_ivp(x0, v0, u, effects):
    """A stop and a breakaway inside one sample: the twin spends the rest of the sample
    sliding the other way, as the solver does (a twin that handled one stick/slip event per
    sample would sit still until the next sample: micrometres off)."""
    p = StageParams()
    ref, switches = _reference_motion(p, effects, x0, v0, u, 40 * T)
    assert len(switches) == 1 and 0 < switches[0] < 40 * T
    assert switches[0] % T > 0.05 * T          # the reversal falls inside a sample, not on its edge
    s = initial_state(x0)._replace(v_mps=v0)
    for k in range(1, 41):
        s = advance(s, u, p, effects)
        xr, vr = ref(k * T)
        assert s.x_m == pytest.approx(xr, abs=EVENT_TOL_M), k
        assert s.v_mps == pytest.approx(vr, abs=EVENT_TOL_MPS), k
    assert math.copysign(1.0, s.v_mps) == math.copysign(1.0, u)


@pytest.mark.parametrize("u, effects", [
    (0.1, Effects()),                                                        # just above f_s
    (0.3, Effects(additive=(CableSpring(stiffness_v_per_m=2.0, centre_m=0.05),))),
    (-0.2, Effects(friction_asymmetry=FrictionAsymmetry(coulomb_delta_v=0.01, viscous_delta_v_per_m_s=0.05))),
    (0.2, Effects(friction_asymmetry=FrictionAsymmetry(coulomb_delta_v=0.01, viscous_delta_v_per_m_s=0.05))),
])
def test_breakaway_from_rest_matches_solve_ivp(u, effects):
    """From rest through the Stribeck dip: the twin's samples against the solver (``EVENT_TOL_M``;
    1.1e-10 m seen with the spring, 1.6e-12 m without)."""
    p = StageParams()
    ref, switches = _reference_motion(p, effects, 0.0, 0.0, u, 200 * T)
    assert not switches
    s = initial_state(0.0)
    for k in range(1, 201):
        s = advance(s, u, p, effects)
        xr, vr = ref(k * T)
        assert s.x_m == pytest.approx(xr, abs=EVENT_TOL_M), k
        assert s.v_mps == pytest.approx(vr, abs=EVENT_TOL_MPS), k
    assert abs(s.x_m) > 1e-5


def test_a_forced_stop_below_stiction_sticks_at_the_solvers_position():
    """Moving, then a reverse force below f_s (with the ripple at x too): the stage stops where
    the solver stops and stays."""
    p = StageParams()
    ref, switches = _reference_motion(p, Effects(), 0.02, 0.01, -0.03, 40 * T)
    assert len(switches) == 1
    s = initial_state(0.02)._replace(v_mps=0.01)
    for k in range(1, 41):
        s = advance(s, -0.03, p)
        assert s.x_m == pytest.approx(ref(k * T)[0], abs=1e-11), k    # 4.6e-12 m seen
    assert s.v_mps == 0.0


class _Damper:
    """A test-only additive force that depends on velocity (no shipped effect does): -c v."""

    def __init__(self, c_V_per_mps: float) -> None:
        self.c = c_V_per_mps

    def force_V(self, x_m, v_mps, t_s):
        return -self.c * v_mps


def _one_sample_reference(p, effects, x0, v0, t0, drive):
    """One sliding sample from (x0, v0) at t0 with the drive force ``drive(t - t0)``, by the solver,
    written from eq. (1) alone."""
    fr, m = p.friction, p.mass_v_per_m_s2

    def rhs(t, y):
        f = drive(t - t0) - p.ripple.force_V(y[0]) + sum(e.force_V(y[0], y[1], t) for e in effects.additive)
        stribeck = fr.coulomb_v + (fr.stiction_v - fr.coulomb_v) * math.exp(-abs(y[1] / fr.stribeck_velocity_m_s) ** fr.stribeck_exponent)
        return [y[1], (f - fr.viscous_v_per_m_s * y[1] - math.copysign(stribeck, y[1])) / m]

    return solve_ivp(rhs, (t0, t0 + T), [x0, v0], rtol=1e-12, atol=1e-15).y[:, -1]


@pytest.mark.parametrize("effects", [
    Effects(additive=(TimePeriodic(frequency_hz=200.0, amplitude_v=0.5, phase_rad=0.3),)),
    Effects(additive=(_Damper(3.0),)),
])
def test_a_time_and_a_velocity_dependent_force_over_a_sample_match_solve_ivp(effects):
    """Late in a run (k = 1234, so t0 matters) with a force that varies within the sample: each
    RK4 stage must see its own time and velocity. One RK4 step over 0.5 rad of a 200 Hz force
    is off by 6.8e-11 m; a stage evaluated at the wrong time is off by about 1e-7 m."""
    p = StageParams()
    s = PlantState(1234, 0.0321, 0.15, 0.0, 0.0)
    s1 = advance(s, 0.4, p, effects)
    xr, vr = _one_sample_reference(p, effects, 0.0321, 0.15, 1234 * T, lambda t: 0.4)
    assert s1.k == 1235
    assert s1.x_m == pytest.approx(xr, abs=3e-10)
    assert s1.v_mps == pytest.approx(vr, abs=1e-6)


def test_the_current_loop_lag_inside_a_sample_matches_solve_ivp():
    """With i(t) = u + (i0 - u) exp(-t / tau) inside the sample, from a state whose current is
    not the command (i0 = -0.3 V, u = 0.7 V). RK4 over T_s = tau / 5 is off by 2.7e-11 m."""
    tau = 2e-3
    p = StageParams(options=TwinOptions(current_loop_tau_s=tau))
    s = PlantState(50, 0.011, 0.08, -0.3, 0.0)
    s1 = advance(s, 0.7, p)
    xr, vr = _one_sample_reference(p, Effects(), 0.011, 0.08, 50 * T,
                                   lambda t: 0.7 + (-0.3 - 0.7) * math.exp(-t / tau))
    assert s1.x_m == pytest.approx(xr, abs=3e-10)
    assert s1.v_mps == pytest.approx(vr, abs=1e-6)
    assert s1.force_V == pytest.approx(0.7 + (-0.3 - 0.7) * math.exp(-T / tau), rel=1e-12)


def test_negative_commands_saturate_at_minus_the_limit():
    a, b = Stage(_flat(input_limit_v=0.5)), Stage(_flat())
    for _ in range(100):
        a.step(-5.0)
        b.step(-0.5)
    assert a.state.x_m == b.state.x_m < 0.0


def test_the_lower_hard_stop_holds_the_stage_at_rest():
    st = Stage(_flat(), x0_m=-0.19)
    for _ in range(2000):
        st.step(-2.0)
    assert st.state.x_m == -0.2 and st.state.v_mps == 0.0


def test_without_a_computation_delay_nothing_is_queued():
    s = advance(initial_state(0.0), 0.5, _flat())
    assert s.u_queued_V == 0.0 and s.force_V == 0.5
    d = advance(initial_state(0.0), 0.5, _flat(computation_delay_samples=1))
    assert d.u_queued_V == 0.5 and d.force_V == 0.0 and d.x_m == 0.0     # u acts from the next sample


def test_initial_state_is_at_rest_at_the_origin_at_t_0():
    assert initial_state() == PlantState(0, 0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("b_per_s, a0_mps2", [(0.0, 20.0), (1000.0, 30.0), (200.0, 15.0)])
def test_the_stop_inside_a_step_is_located_on_the_rk4_step(b_per_s, a0_mps2):
    """``_zero_crossing`` against a bracketing root finder on the same RK4 step: the stop time to
    1e-6 of the step, whether the secant converges (linear v) or runs out of iterations (a
    strongly curved v, b T_s = 0.4)."""
    from scipy.optimize import brentq
    from arcdrive.twin.plant import _rk4, _zero_crossing

    acc = lambda x, v, t: -a0_mps2 - b_per_s * v
    v0, h = 0.004, T
    _, v_end = _rk4(acc, 0.0, v0, 0.0, h)
    assert v_end < 0.0
    root = brentq(lambda s: _rk4(acc, 0.0, v0, 0.0, s)[1], 0.0, h, xtol=1e-18)
    tau = _zero_crossing(acc, 0.0, v0, 0.0, h, v_end)
    assert tau == pytest.approx(root, abs=1e-6 * h)
    assert abs(_rk4(acc, 0.0, v0, 0.0, tau)[1]) <= 1e-6 * v0


def test_a_velocity_dependent_force_is_zero_while_stuck():
    """At rest the additive forces are taken at v = 0: a damper adds nothing, so a command below
    f_s holds the stage (a damper evaluated at any other velocity would push it away)."""
    s = advance(initial_state(0.0), 0.05, _flat(), Effects(additive=(_Damper(3.0),)))
    assert s.x_m == 0.0 and s.v_mps == 0.0


def test_the_stiction_decision_takes_a_time_dependent_force_at_the_stops_own_time():
    """The stage moves towards +x under a disturbance that steps to -1 V at t = 0 (eq. 4's
    Delta) and stops inside the first sample, at t_stop > 0. There the disturbance is on,
    |Delta| > f_s, and the stage goes away backwards at once, as the solver has it. The force
    taken at any time before 0 would be 0: the stage would stick for the rest of the sample
    and end it about 3e-7 m from the solver (EVENT_TOL_M is 2e-8 m)."""
    from arcdrive.twin.effects import Disturbance

    p = StageParams(ripple=NO_RIPPLE)
    effects = Effects(additive=(Disturbance(step_v=-1.0, step_time_s=0.0),))
    ref, switches = _reference_motion(p, effects, 0.0, 0.0036, 0.0, 10 * T)
    assert len(switches) == 1 and 0.2 * T < switches[0] < 0.8 * T
    s = initial_state(0.0)._replace(v_mps=0.0036)
    for k in range(1, 11):
        s = advance(s, 0.0, p, effects)
        xr, vr = ref(k * T)
        assert s.x_m == pytest.approx(xr, abs=EVENT_TOL_M), k
        assert s.v_mps == pytest.approx(vr, abs=EVENT_TOL_MPS), k
    assert s.v_mps < 0.0


# A frictionless mass of 2 V/(m/s²), 1 ms samples, no ripple, stops far away: motion by hand.
_FREE_M, _FREE_T = 2.0, 1e-3
_FREE = StageParams(_FREE_M, FrictionParams(0.0, 0.0, 0.0), NO_RIPPLE,
                    TwinOptions(sample_period_s=_FREE_T, stroke_min_m=-10.0, stroke_max_m=10.0))


def _free_run(effects, u, n):
    s, out = initial_state(), []
    for k in range(n):
        s = advance(s, u(k), _FREE, effects)
        out.append(s)
    return out


def test_a_pulse_delayed_by_one_and_a_half_samples_acts_over_its_own_sample_length():
    """1 V during sample 0 only, delayed 1.5 T (n = 1 whole sample, φ = 0.5): the force acts
    from 1.5 T to 2.5 T, the second half of sample 1 (the newer command) and the first half of
    sample 2 (the older one, two samples back). Then v = T/M and
    x(kT) = T²/(2M) + (T/M)(kT − 2.5 T); taking the older command from the wrong end of the
    history would end the pulse at 2 T."""
    from arcdrive.twin import InputDelay

    T_, M_ = _FREE_T, _FREE_M
    states = _free_run(Effects(input_delay=InputDelay(1.5 * T_)), lambda k: 1.0 if k == 0 else 0.0, 10)
    assert states[0].x_m == 0.0 and states[0].v_mps == 0.0
    assert states[1].v_mps == pytest.approx(0.5 * T_ / M_, abs=1e-15)
    assert states[2].v_mps == pytest.approx(T_ / M_, abs=1e-15)
    for k in (3, 6, 10):
        assert states[k - 1].x_m == pytest.approx(T_ * T_ / (2 * M_) + T_ / M_ * (k - 2.5) * T_,
                                                  abs=1e-15), k


def test_the_delayed_commands_kept_are_the_last_n_plus_one():
    """With a delay of 2.7 T (n = 2) the state keeps u_k, u_k-1, u_k-2, newest first: the
    older command of the next sample is the oldest of them, and nothing older is carried."""
    from arcdrive.twin import InputDelay

    states = _free_run(Effects(input_delay=InputDelay(2.7 * _FREE_T)), lambda k: float(k + 1), 5)
    assert [s.u_past_V for s in states] == [(1.0,), (2.0, 1.0), (3.0, 2.0, 1.0), (4.0, 3.0, 2.0),
                                            (5.0, 4.0, 3.0)]


@pytest.mark.parametrize("delay_samples", [None, 1.5])
def test_each_held_part_of_a_sample_sees_its_own_time(delay_samples):
    """A 5.3 Hz force A cos(ωt) on the free mass from rest, with u = 0: v = A sin(ωt)/(Mω) and
    x = A (1 − cos ωt)/(Mω²), whether a sample is one held part or two (a delay of 1.5 T splits
    each sample at T/2). RK4 over ωT = 0.033 rad is off by at most 1.1e-12 m and 6.4e-12 m/s
    over these 80 samples (the bounds are 10 times that); a part that started at the wrong
    time (t0 − T/2 for the second part, or t0 + 1 s, which a whole number of hertz would hide)
    is micrometres off. Cos, not sin: a force of 0 at t = 0 would leave the massless-friction
    stage stuck for the first sample."""
    from arcdrive.twin import InputDelay

    A, w = 1.0, 2 * math.pi * 5.3
    effects = Effects(additive=(TimePeriodic(frequency_hz=5.3, amplitude_v=A, phase_rad=math.pi / 2),),
                      input_delay=None if delay_samples is None else InputDelay(delay_samples * _FREE_T))
    states = _free_run(effects, lambda k: 0.0, 80)
    for k in (1, 10, 80):
        t = k * _FREE_T
        assert states[k - 1].x_m == pytest.approx(A * (1 - math.cos(w * t)) / (_FREE_M * w * w), abs=1e-11), k
        assert states[k - 1].v_mps == pytest.approx(A * math.sin(w * t) / (_FREE_M * w), abs=1e-10), k
