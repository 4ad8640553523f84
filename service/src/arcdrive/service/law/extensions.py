"""Law extensions (``arcdrive.protocol`` BasisSpec) as regressor columns, evaluated on the
desired trajectory as eq. (20) is. Each adds θ_k φ_k(t, y_d, ẏ_d) to u_a; since
u_a = -φ_d^T θ, the column that enters φ_d is -φ_k.

t is the loop time (``AxisCore`` passes it), not the time since the trajectory began, so a
time-periodic force keeps its phase from one trajectory to the next.
"""
from __future__ import annotations

from arcdrive.protocol.effects import KINDS, TERM_SHORT, Term, phi, theta_unit
from arcdrive.protocol.messages import BasisSpec


def phi_k(spec: BasisSpec, t_s: float, y_m: float, v_mps: float) -> float:
    """φ_k(t, y, ẏ) of one spec (the force per unit θ_k the input must supply): the
    protocol's definition of the column (``arcdrive.protocol.effects.phi``)."""
    return phi(spec.kind, spec.term, spec.parameter, t_s, y_m, v_mps)


def names(specs: tuple[BasisSpec, ...]) -> list[tuple[str, str]]:
    """(name, unit) of each extension's θ_k: ``x<i>_<kind>_<term>``, at most 16 ASCII bytes."""
    return [(f"x{i}_{KINDS[s.kind].short}_{TERM_SHORT[s.term]}"[:16], theta_unit(s.kind, s.term))
            for i, s in enumerate(specs, 1)]


def describe(spec: BasisSpec) -> str:
    """One readable line: kind, term and parameter with its unit."""
    info = KINDS[spec.kind]
    par = f" {info.parameter if spec.term is not Term.ABS_COULOMB else 'slope_s_per_m'} = " \
          f"{spec.parameter:.6g} {info.parameter_unit}" if spec.parameter else ""
    return f"{info.name} {spec.term.name.lower()}{par}"
