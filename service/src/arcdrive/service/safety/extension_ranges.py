"""Physical ranges a law extension must lie in on this axis, checked before a set is accepted
from a LawExtensions command or loaded from an axis's extensions file.

The wire (``codec``) checks each number on its own; only the axis knows what the numbers
must mean. A column φ_k (``arcdrive.protocol.effects.phi``, eq. 20) is taken only if

- position_periodic: 2 encoder counts ≤ P ≤ the stroke's length (a shorter period aliases in
  the measured position, a longer one is a ramp the law's θ_1 … θ_3 already hold);
- time_periodic: 0 < f < 1 / (2 T_s), below the loop's Nyquist frequency;
- stribeck: v_s within [``V_S_MIN_M_S``, v_max]; abs_coulomb: slope ≤ ``SLOPE_MAX_S_PER_M``;
- and in every case φ_k is finite (and raises nothing) at the ends and the middle of the soft
  stroke, of the speed range [−v_max, v_max] (and ±1 nm/s) and of a year of loop time: the
  ranges above keep it finite between them; these points catch a kind added without one.
  Some 30 evaluations per spec: cheap enough for the loop thread, which applies the set.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

from arcdrive.protocol import messages as m
from arcdrive.protocol.effects import EffectKind, Term, phi
from arcdrive.protocol.enums import Reason
from arcdrive.protocol.errors import CommandRejected
from arcdrive.protocol.messages.drive import POSITION_M_PER_COUNT
from arcdrive.service.config import SafetyConfig
from arcdrive.service.law.extensions import describe
from arcdrive.service.safety.validate import reject

V_S_MIN_M_S = 1e-6            # a Stribeck speed below 1 µm/s is below one count per second
SLOPE_MAX_S_PER_M = 1e9       # S_f's slope: beyond this it is a sign function already
_T_GRID_S = (0.0, 8.64e4 * 365)   # loop time: the start, a year on


def _range(spec: m.BasisSpec, safety: SafetyConfig, period_s: float) -> str:
    """What is wrong with the spec's parameter on this axis ("" if nothing)."""
    p = spec.parameter
    if spec.kind is EffectKind.POSITION_PERIODIC:
        lo, hi = 2 * POSITION_M_PER_COUNT, safety.stroke_max_m - safety.stroke_min_m
        if not lo <= p <= hi:
            return (f"period_m = {p!r} is outside [{lo:g}, {hi:g}] m (2 encoder counts of "
                    f"{POSITION_M_PER_COUNT:g} m to the soft stroke's length)")
    elif spec.kind is EffectKind.TIME_PERIODIC:
        nyquist_hz = 0.5 / period_s
        if not 0.0 < p < nyquist_hz:
            return (f"frequency_hz = {p!r} is outside (0, {nyquist_hz:g}) Hz (below the "
                    f"loop's Nyquist frequency 1 / (2 T_s), T_s = {period_s:g} s)")
    elif spec.term is Term.STRIBECK and not V_S_MIN_M_S <= p <= safety.v_max_m_s:
        return (f"velocity_scale_m_s = {p!r} is outside [{V_S_MIN_M_S:g}, {safety.v_max_m_s:g}] "
                "m/s (to the axis's safety.v_max_m_s)")
    elif spec.term is Term.ABS_COULOMB and not 0.0 < p <= SLOPE_MAX_S_PER_M:
        return f"slope_s_per_m = {p!r} is outside (0, {SLOPE_MAX_S_PER_M:g}] s/m"
    return ""


def _finite(spec: m.BasisSpec, safety: SafetyConfig) -> str:
    """"" if φ_k is finite at every sampled (t, y, ẏ), else where it is not."""
    ys = (safety.stroke_min_m, 0.0, safety.stroke_max_m)
    vs = (-safety.v_max_m_s, -1e-9, 0.0, 1e-9, safety.v_max_m_s)
    for t in _T_GRID_S:
        for y in ys:
            for v in vs:
                try:
                    value = phi(spec.kind, spec.term, spec.parameter, t, y, v)
                except (ArithmeticError, ValueError) as err:
                    value, why = math.nan, str(err)
                else:
                    why = f"φ = {value!r}"
                if not math.isfinite(value):
                    return f"φ is not finite at t = {t:g} s, y = {y:g} m, ẏ = {v:g} m/s ({why})"
    return ""


def check(specs: Sequence[m.BasisSpec], safety: SafetyConfig, period_s: float) -> None:
    """CommandRejected (INFEASIBLE) naming the first spec outside its range, and the range."""
    for i, spec in enumerate(specs):
        why = _range(spec, safety, period_s) or _finite(spec, safety)
        if why:
            raise reject(Reason.INFEASIBLE, f"extensions[{i}] ({describe(spec)}): {why}")


def refusal(specs: Sequence[m.BasisSpec], safety: SafetyConfig, period_s: float) -> str:
    """``check``'s text, or "" when every spec is in range (for a file read at start)."""
    try:
        check(specs, safety, period_s)
    except CommandRejected as err:
        return str(err)
    return ""
