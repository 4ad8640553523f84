"""The twin's physics: stiction, friction, ripple, integration, encoder and options."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from arcdrive.twin import (
    CableSpring, Effects, FrictionAsymmetry, FrictionParams, PayloadStep, RippleParams, Stage, StageParams,
    TimePeriodic, TwinOptions, advance, initial_state)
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
    fs = p.friction.stiction_V
    s = initial_state(0.01)
    for _ in range(2000):
        s = advance(s, sign * (fs - 1e-4), p)
    assert s.x_m == 0.01 and s.v_mps == 0.0
    for _ in range(50):
        s = advance(s, sign * (fs + 1e-3), p)
    assert sign * (s.x_m - 0.01) > 0 and sign * s.v_mps > 0


def _friction(v, fr):
    return fr.viscous_V_per_mps * v + math.copysign(
        fr.coulomb_V + (fr.stiction_V - fr.coulomb_V) * math.exp(-abs(v / fr.stribeck_velocity_mps) ** fr.stribeck_exponent), v)


def test_free_deceleration_matches_friction_and_stops_for_good():
    p = _flat()
    fr, m = p.friction, p.mass_V_per_mps2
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
    fr, m = p.friction, p.mass_V_per_mps2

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
    a = Stage(_flat(input_limit_V=0.5))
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
    spring = Effects(additive=(CableSpring(stiffness_V_per_m=2.0, centre_m=0.0),))
    st = Stage(_flat(), spring, x0_m=0.1)                     # spring force 0.2 V > f_s
    st.step(0.0)
    assert st.state.v_mps < 0
    tp = Effects(additive=(TimePeriodic(frequency_hz=37.0, amplitude_V=0.5),))
    a, b = Stage(_flat(), tp), Stage(_flat())
    for _ in range(200):
        a.step(0.0)
        b.step(0.0)
    assert a.state.x_m != 0.0 and b.state.x_m == 0.0


def test_asymmetric_friction_breaks_away_at_different_levels():
    asym = Effects(friction_asymmetry=FrictionAsymmetry(coulomb_delta_V=0.02))
    fs = FrictionParams().stiction_V
    for u, moves in ((fs + 0.01, False), (-(fs + 0.01), True)):   # + side needs fs + 0.02
        st = Stage(_flat(), asym)
        for _ in range(50):
            st.step(u)
        assert (st.state.x_m != 0.0) == moves


def test_payload_step_changes_the_mass_at_its_time():
    step = Effects(payload_steps=(PayloadStep(time_s=0.04, mass_delta_V_per_mps2=0.06),))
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
    Returns a function t -> (x, v)."""
    from arcdrive.twin.plant import friction_levels, sliding_friction_V

    terms = ripple_terms(p)
    fr, m = p.friction, p.mass_V_per_mps2
    segments, t, x, v = [], 0.0, x0, v0
    while t < t_end:
        if v == 0.0:
            f = applied_force_V(x, 0.0, t, u, terms, effects)
            direction = 1.0 if f > 0.0 else -1.0
            if abs(f) <= friction_levels(direction, p, effects)[2]:
                segments.append((t, t_end, lambda tt, x=x: (x, 0.0)))     # stuck for good: u is constant
                break
        else:
            direction = 1.0 if v > 0.0 else -1.0
        levels = friction_levels(direction, p, effects)

        def rhs(tt, y, direction=direction, levels=levels):
            f_a = applied_force_V(y[0], y[1], tt, u, terms, effects)
            return [y[1], (f_a - sliding_friction_V(y[1], direction, *levels,
                                                    fr.stribeck_velocity_mps, fr.stribeck_exponent)) / m]

        stop = lambda tt, y: y[1]
        stop.terminal, stop.direction = True, -direction
        # the first instant of a breakaway has v = 0 exactly: skip the event there
        sol = solve_ivp(rhs, (t, t_end), [x, v], events=stop, rtol=1e-12, atol=1e-15,
                        dense_output=True, first_step=1e-9)
        t1 = sol.t[-1]
        segments.append((t, t1, lambda tt, sol=sol: tuple(sol.sol(tt))))
        if sol.status == 1:
            x, v, t = sol.y_events[0][0][0], 0.0, sol.t_events[0][0]
        else:
            break

    def at(tt):
        for a, b, f in segments:
            if a <= tt <= b:
                return f(tt)
        raise AssertionError(tt)
    return at, [s[0] for s in segments[1:]]


@pytest.mark.parametrize("x0, v0, u", [
    (0.0123, 0.02, -1.0),     # reversal: stops within the 3rd sample, away backwards at once
    (-0.031, -0.015, 0.6),    # the same towards +x, a weaker force
    (0.02, 0.01, -0.05),      # below f_s alone, above it with the ripple at x: a slow reversal
])
def test_forced_reversal_matches_solve_ivp(x0, v0, u):
    """A stop and a breakaway inside one sample: the twin spends the rest of the sample
    sliding the other way, as the solver does (a twin that handled one stick/slip event per
    sample would sit still until the next sample: micrometres off)."""
    p = StageParams()
    ref, switches = _reference_motion(p, Effects(), x0, v0, u, 40 * T)
    assert len(switches) == 1 and 0 < switches[0] < 40 * T
    assert switches[0] % T > 0.05 * T          # the reversal falls inside a sample, not on its edge
    s = initial_state(x0)._replace(v_mps=v0)
    for k in range(1, 41):
        s = advance(s, u, p)
        xr, vr = ref(k * T)
        assert s.x_m == pytest.approx(xr, abs=EVENT_TOL_M), k
        assert s.v_mps == pytest.approx(vr, abs=EVENT_TOL_MPS), k
    assert math.copysign(1.0, s.v_mps) == math.copysign(1.0, u)


@pytest.mark.parametrize("u, effects", [
    (0.1, Effects()),                                                        # just above f_s
    (0.3, Effects(additive=(CableSpring(stiffness_V_per_m=2.0, centre_m=0.05),))),
    (-0.2, Effects(friction_asymmetry=FrictionAsymmetry(coulomb_delta_V=0.01))),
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
