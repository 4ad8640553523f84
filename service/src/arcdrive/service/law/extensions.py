"""Law extensions (``arcdrive.protocol`` BasisSpec) as regressor columns, evaluated on the
desired trajectory as eq. (20) is. Each adds θ_k φ_k(t, y_d, ẏ_d) to u_a; since
u_a = -φ_d^T θ, the column that enters φ_d is -φ_k.

t is the loop time (``AxisCore`` passes it), not the time since the trajectory began, so a
time-periodic force keeps its phase from one trajectory to the next.
"""
from __future__ import annotations

import math

from arcdrive.protocol.effects import KINDS, EffectKind, Term, theta_unit
from arcdrive.protocol.messages import BasisSpec
from arcdrive.service.law.regressor import SF_GAIN_S_PER_M, s_f

_SHORT = {EffectKind.POSITION_PERIODIC: "pp", EffectKind.TIME_PERIODIC: "tp",
          EffectKind.POSITION_SPRING: "spring", EffectKind.FRICTION_ASYMMETRY: "fa",
          EffectKind.STRIBECK: "stribeck"}
_TERM = {Term.SIN: "s", Term.COS: "c", Term.POSITION: "y", Term.ABS_VELOCITY: "abs_v",
         Term.ABS_COULOMB: "abs_sf", Term.STRIBECK: "sv"}


def phi_k(spec: BasisSpec, t_s: float, y_m: float, v_mps: float) -> float:
    """φ_k(t, y, ẏ) of one spec (the force per unit θ_k the input must supply)."""
    term, p = spec.term, spec.parameter
    if term in (Term.SIN, Term.COS):
        arg = 2.0 * math.pi * (y_m / p if spec.kind is EffectKind.POSITION_PERIODIC else p * t_s)
        return math.sin(arg) if term is Term.SIN else math.cos(arg)
    if term is Term.POSITION:
        return y_m
    if term is Term.ABS_VELOCITY:
        return abs(v_mps)
    if term is Term.ABS_COULOMB:
        return abs((2.0 / math.pi) * math.atan(p * v_mps))
    if term is Term.STRIBECK:
        return s_f(v_mps) * math.exp(-(v_mps / p) ** 2)
    raise AssertionError(term)                 # the protocol admits no other term


def names(specs: tuple[BasisSpec, ...]) -> list[tuple[str, str]]:
    """(name, unit) of each extension's θ_k: ``x<i>_<kind>_<term>``, at most 16 ASCII bytes."""
    return [(f"x{i}_{_SHORT[s.kind]}_{_TERM[s.term]}"[:16], theta_unit(s.kind, s.term))
            for i, s in enumerate(specs, 1)]


def describe(spec: BasisSpec) -> str:
    """One readable line: kind, term and parameter with its unit."""
    info = KINDS[spec.kind]
    par = f" {info.parameter if spec.term is not Term.ABS_COULOMB else 'slope_s_per_m'} = " \
          f"{spec.parameter:.6g} {info.parameter_unit}" if spec.parameter else ""
    return f"{info.name} {spec.term.name.lower()}{par}"


assert SF_GAIN_S_PER_M > 0   # STRIBECK uses the law's S_f (protocol/effects.py says so)
