"""Law extensions (``arcdrive.protocol`` BasisSpec) as regressor columns, evaluated on the
desired trajectory as eq. (20) is. Each adds θ_k φ_k(t, y_d, ẏ_d) to u_a; since
u_a = -φ_d^T θ, the column that enters φ_d is -φ_k.

t is the loop time (``AxisCore`` passes it), not the time since the trajectory began, so a
time-periodic force keeps its phase from one trajectory to the next.

A friction map's columns are hats of the set's knots (``knots``, computed once per set): each
BasisSpec holds one knot, and its hat reaches to the neighbouring knots of the same set.
"""
from __future__ import annotations

from arcdrive.protocol.effects import KINDS, TERM_SHORT, Term, map_knots, phi, theta_unit
from arcdrive.protocol.messages import BasisSpec


def knots(specs: tuple[BasisSpec, ...]) -> tuple[float, ...]:
    """The friction-map knots of a set of specs (() when it holds no map column)."""
    return map_knots((s.term, s.parameter) for s in specs)


def phi_k(spec: BasisSpec, t_s: float, y_m: float, v_mps: float,
          set_knots: tuple[float, ...] = ()) -> float:
    """φ_k(t, y, ẏ) of one spec (the force per unit θ_k the input must supply): the
    protocol's definition of the column (``arcdrive.protocol.effects.phi``); ``set_knots``:
    ``knots`` of the spec's set, for a friction-map column."""
    return phi(spec.kind, spec.term, spec.parameter, t_s, y_m, v_mps, set_knots)


def names(specs: tuple[BasisSpec, ...]) -> list[tuple[str, str]]:
    """(name, unit) of each extension's θ_k: ``x<i>_<kind>_<term>``, at most 16 ASCII bytes."""
    return [(f"x{i}_{KINDS[s.kind].short}_{TERM_SHORT[s.term]}"[:16], theta_unit(s.kind, s.term))
            for i, s in enumerate(specs, 1)]


def describe(spec: BasisSpec) -> str:
    """One readable line: kind, term and parameter with its unit."""
    info = KINDS[spec.kind]
    par = f" {info.parameter if spec.term is not Term.ABS_COULOMB else 'slope_s_per_m'} = " \
          f"{spec.parameter:.6g} {info.parameter_unit}" if spec.parameter or info.parameter == "knot_m" else ""
    return f"{info.name} {spec.term.name.lower()}{par}"
