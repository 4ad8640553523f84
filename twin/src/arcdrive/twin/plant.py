"""The stage as a pure function: ``advance(state, u_V, params, effects) -> state``.

Dynamics (eqs. 1-4 with service/law/PAPER.md item 2):
    M x'' = i - B x' - [f_c + (f_s - f_c) exp(-|x'/v_s|^xi)] sgn(x') - F_r(x) + Delta + effects
where i is the force the current loop delivers (equal to u, or u through a first-order lag).

Integration inside one sample: u is held (zero-order hold over T_s). While the sliding direction
is fixed the right-hand side is smooth, so one classical RK4 step spans the sample. When the
velocity would change sign inside the sample, the instant of v = 0 is located (secant
iteration on the RK4 step), and the stiction law decides what happens next: the stage sticks
while |net applied force| <= f_s, otherwise it breaks away in the direction of that force.
While stuck the force is re-examined at every sample boundary.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from arcdrive.twin.effects import Effects
from arcdrive.twin.params import StageParams

_NO_EFFECTS = Effects()


class PlantState(NamedTuple):
    k: int               # samples elapsed; the next sample starts at t = k T_s (exact, no drift)
    x_m: float           # true position (not quantized)
    v_mps: float         # true velocity; exactly 0.0 means stuck
    force_V: float       # force the current loop delivers at the start of the next sample
    u_queued_V: float    # command waiting out the computation delay (0 when there is none)
    u_past_V: tuple[float, ...] = ()  # commands of the last samples, newest first (input_delay)


def initial_state(x0_m: float = 0.0, v0_mps: float = 0.0) -> PlantState:
    """At ``x0_m`` with velocity ``v0_mps`` (at rest by default), at t = 0."""
    return PlantState(0, x0_m, v0_mps, 0.0, 0.0)


def ripple_terms(params: StageParams) -> tuple[tuple[float, float, float], ...]:
    """(k w, a_k, b_k) per harmonic, for F_r(x) = sum a_k sin(k w x) + b_k cos(k w x) (eq. 5)."""
    w = 2.0 * math.pi / params.ripple.pitch_m
    return tuple((k * w, a, b) for k, a, b in params.ripple.harmonics)


def applied_force_V(x_m: float, v_mps: float, t_s: float, drive_V: float,
                    ripple: tuple[tuple[float, float, float], ...], effects: Effects) -> float:
    """Every force on the stage except friction: drive - F_r(x) + Delta + undeclared effects."""
    f = drive_V
    for kw, a, b in ripple:
        f -= a * math.sin(kw * x_m) + b * math.cos(kw * x_m)
    for effect in effects.additive:
        f += effect.force_V(x_m, v_mps, t_s)
    return f


def friction_levels(direction: float, params: StageParams, effects: Effects,
                    x_m: float = 0.0) -> tuple[float, float, float]:
    """(B, f_c, f_s) for motion in ``direction`` (+1 or -1) at ``x_m``, with any direction
    asymmetry and friction map (the map raises f_c and f_s alike)."""
    fr = params.friction
    b, fc, fs = fr.viscous_v_per_m_s, fr.coulomb_v, fr.stiction_v
    fmap = effects.friction_map
    if fmap is not None:
        dc, db = fmap.levels(x_m)
        b, fc, fs = b + db, fc + dc, fs + dc
    asym = effects.friction_asymmetry
    if asym is not None:
        b += direction * asym.viscous_delta_v_per_m_s
        fc += direction * asym.coulomb_delta_v
        fs += direction * asym.coulomb_delta_v
    return b, fc, fs


def sliding_friction_V(v_mps: float, direction: float, b: float, fc: float, fs: float,
                       v_s: float, xi: float) -> float:
    """Eq. (3) with friction opposing motion; ``direction`` fixes sgn(v) (it matters at v = 0)."""
    return b * v_mps + direction * (fc + (fs - fc) * math.exp(-abs(v_mps / v_s) ** xi))


def advance(state: PlantState, u_V: float, params: StageParams, effects: Effects = _NO_EFFECTS,
            ripple: tuple[tuple[float, float, float], ...] | None = None) -> PlantState:
    """Advance the stage by one sample T_s with the command ``u_V`` held constant.

    ``ripple`` may carry ``ripple_terms(params)`` precomputed by a caller that steps often.
    With an ``input_delay`` of n + φ samples the drive holds u_{k-n-1} for the first φ T_s of
    sample k and u_{k-n} for the rest: two held segments, each integrated as below.
    """
    opt = params.options
    if ripple is None:
        ripple = ripple_terms(params)
    if opt.input_limit_v is not None:
        u_V = min(max(u_V, -opt.input_limit_v), opt.input_limit_v)
    if opt.computation_delay_samples:
        u_now, queued = state.u_queued_V, u_V
    else:
        u_now, queued = u_V, 0.0
    t0 = state.k * opt.sample_period_s
    mass = effects.mass_v_per_m_s2(params.mass_v_per_m_s2, t0) if effects.payload_steps else params.mass_v_per_m_s2
    past = state.u_past_V
    if effects.input_delay is None:
        segments: tuple[tuple[float, float], ...] = ((opt.sample_period_s, u_now),)
    else:
        n, phi = divmod(effects.input_delay.delay_s / opt.sample_period_s, 1.0)
        n = int(n)
        history = (u_now,) + past
        older = history[n + 1] if n + 1 < len(history) else 0.0
        newer = history[n] if n < len(history) else 0.0
        segments = tuple(seg for seg in ((phi * opt.sample_period_s, older),
                                         ((1.0 - phi) * opt.sample_period_s, newer)) if seg[0] > 0.0)
        past = history[:n + 1]
    x, v, i, t_local = state.x_m, state.v_mps, state.force_V, 0.0
    for length, u_seg in segments:
        x, v, i = _held(x, v, i, u_seg, t0 + t_local, length, mass, params, effects, ripple)
        t_local += length
    if x <= opt.stroke_min_m:
        x, v = opt.stroke_min_m, max(v, 0.0)
    elif x >= opt.stroke_max_m:
        x, v = opt.stroke_max_m, min(v, 0.0)
    return PlantState(state.k + 1, x, v, i, queued, past)


def _held(x: float, v: float, i0: float, u_now: float, t0: float, length: float, mass: float,
          params: StageParams, effects: Effects,
          ripple: tuple[tuple[float, float, float], ...]) -> tuple[float, float, float]:
    """Integrate over ``length`` seconds from t0 with the command ``u_now`` held; (x, v, i) after."""
    tau = params.options.current_loop_tau_s
    if tau <= 0.0:
        i0 = u_now

    def drive(t_local: float) -> float:
        # current loop: i' = (u - i) / tau, exact under the zero-order hold
        if tau > 0.0:
            return u_now + (i0 - u_now) * math.exp(-t_local / tau)
        return u_now

    v_s, xi = params.friction.stribeck_velocity_m_s, params.friction.stribeck_exponent
    t_local, remaining = 0.0, length
    for _ in range(4):  # at most a few stick/slip events inside one sample
        if remaining <= 0.0:
            break
        if v == 0.0:
            f = applied_force_V(x, 0.0, t0 + t_local, drive(t_local), ripple, effects)
            direction = 1.0 if f > 0.0 else -1.0
            _, _, fs = friction_levels(direction, params, effects, x)
            if abs(f) <= fs:
                break  # stuck: stays at x for the rest of the segment
        else:
            direction = 1.0 if v > 0.0 else -1.0
        levels = friction_levels(direction, params, effects, x)  # x moves µm in a sample

        def acc(xx: float, vv: float, tl: float) -> float:
            f_a = applied_force_V(xx, vv, t0 + tl, drive(tl), ripple, effects)
            return (f_a - sliding_friction_V(vv, direction, *levels, v_s, xi)) / mass

        x1, v1 = _rk4(acc, x, v, t_local, remaining)
        if v1 * direction > 0.0:
            x, v, t_local, remaining = x1, v1, t_local + remaining, 0.0
            break
        # The velocity reaches zero inside the step: find when, then let stiction decide.
        h = _zero_crossing(acc, x, v, t_local, remaining, v1)
        x, _ = _rk4(acc, x, v, t_local, h)
        v, t_local, remaining = 0.0, t_local + h, remaining - h
    return x, v, drive(length)


def _rk4(acc, x: float, v: float, t: float, h: float) -> tuple[float, float]:
    a1 = acc(x, v, t)
    a2 = acc(x + 0.5 * h * v, v + 0.5 * h * a1, t + 0.5 * h)
    v2 = v + 0.5 * h * a1
    a3 = acc(x + 0.5 * h * v2, v + 0.5 * h * a2, t + 0.5 * h)
    v3 = v + 0.5 * h * a2
    a4 = acc(x + h * v3, v + h * a3, t + h)
    v4 = v + h * a3
    return (x + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
            v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4))


def _zero_crossing(acc, x: float, v0: float, t: float, h: float, v_end: float) -> float:
    """Time into the step at which v = 0, by secant iteration on the RK4 step."""
    lo, v_lo, hi, v_hi = 0.0, v0, h, v_end
    for _ in range(6):
        if v_lo == v_hi:
            break
        mid = lo - v_lo * (hi - lo) / (v_hi - v_lo)
        mid = min(max(mid, 0.0), h)
        _, v_mid = _rk4(acc, x, v0, t, mid)
        if abs(v_mid) < 1e-12:
            return mid
        if v_mid * v0 > 0.0:
            lo, v_lo = mid, v_mid
        else:
            hi, v_hi = mid, v_mid
    return lo - v_lo * (hi - lo) / (v_hi - v_lo) if v_hi != v_lo else hi
