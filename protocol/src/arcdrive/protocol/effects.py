"""Effect kinds: one table for the analyzer's families, the twin's undeclared effects and the
law extensions a daemon accepts (``LawExtensions``).

A kind names a physical effect; a ``Term`` is one regressor column it may add to an adaptive
law, evaluated on the desired trajectory (t, y_d, ẏ_d) as eq. (20) is. A ``BasisSpec`` adds
the force θ_k φ_k(t, y_d, ẏ_d) to the law's model compensation u_a, so θ_k has the sign and
unit of the input (a force that opposes motion has a positive θ_k, as the analyzer fits it).

| kind | id | terms (φ_k) | parameter of the terms | repeatable |
|---|---|---|---|---|
| position_periodic | 1 | SIN, COS of 2π y / P | P, period_m (m) | yes |
| time_periodic | 2 | SIN, COS of 2π f t (t: loop time) | f, frequency_hz (Hz) | yes |
| position_spring | 3 | POSITION: y | none (0) | no |
| friction_asymmetry | 4 | ABS_VELOCITY: abs(ẏ); ABS_COULOMB: abs(S_f(ẏ)) | ABS_COULOMB: slope of S_f (s/m) | no |
| stribeck | 5 | STRIBECK: S_f(ẏ) exp(-(ẏ/v_s)²) | v_s, velocity_scale_m_s (m/s) | no |
| input_delay | 6 | none: not a column of the law | – | no |
| parameter_drift | 7 | none: θ_1 / d_n already adapt a step | – | yes |
| friction_map | 8 | COULOMB_MAP: S_f(ẏ) B_i(y); VISCOUS_MAP: ẏ B_i(y) | y_i, the knot of B_i (m, any sign) | no |

S_f in STRIBECK and COULOMB_MAP is the law's (2/π) atan(1000 ẏ) (Sec. 5.3).

A friction map is Coulomb and viscous friction that vary along the stroke, as piecewise-linear
hat functions B_i of position: the knots are the parameters of the set's map columns, sorted
(``map_knots``, both terms' knots together); B_i is 1 at y_i, falls linearly to 0 at the
neighbouring knots, and the first and last stay 1 beyond the end knots, so Σ B_i = 1
everywhere (``hat``). A column's value therefore depends on the other map columns of its set.
"""
import math
from collections.abc import Iterable
from dataclasses import dataclass
from enum import IntEnum

from arcdrive.protocol.errors import ConfigError


class EffectKind(IntEnum):
    POSITION_PERIODIC = 1
    TIME_PERIODIC = 2
    POSITION_SPRING = 3
    FRICTION_ASYMMETRY = 4
    STRIBECK = 5
    INPUT_DELAY = 6
    PARAMETER_DRIFT = 7
    FRICTION_MAP = 8


class Term(IntEnum):
    """One regressor column φ_k(t, y, ẏ) of a law extension."""

    SIN = 1  # sin(2π y / P) or sin(2π f t)
    COS = 2  # cos(2π y / P) or cos(2π f t)
    POSITION = 3  # y
    ABS_VELOCITY = 4  # |ẏ|
    ABS_COULOMB = 5  # |S_f(ẏ)|, S_f = (2/π) atan(slope ẏ)
    STRIBECK = 6  # S_f(ẏ) exp(-(ẏ/v_s)²)
    COULOMB_MAP = 7  # S_f(ẏ) B_i(y), the hat of knot y_i
    VISCOUS_MAP = 8  # ẏ B_i(y)


# each term's part of a law column's name (``extensions.names``: x<i>_<kind>_<term>)
TERM_SHORT = {Term.SIN: "s", Term.COS: "c", Term.POSITION: "y", Term.ABS_VELOCITY: "abs_v",
              Term.ABS_COULOMB: "abs_sf", Term.STRIBECK: "sv", Term.COULOMB_MAP: "fc",
              Term.VISCOUS_MAP: "b"}
SF_SLOPE_S_PER_M = 1000.0  # S_f of the STRIBECK term, the law's (2/π) atan(1000 ẏ) (Sec. 5.3)


@dataclass(frozen=True, slots=True)
class KindInfo:
    name: str  # the analyzer's and the twin's name of the kind
    short: str  # its part of a law column's name ("" = it adds no column)
    terms: tuple[Term, ...]  # the columns it may add to a law; () = none
    parameter: str  # what BasisSpec.parameter holds for its periodic/shape terms ("" = none)
    parameter_unit: str
    theta_unit: str  # unit of θ_k (the input is in volts)
    repeatable: bool  # may appear more than once in one model


KINDS: dict[EffectKind, KindInfo] = {
    EffectKind.POSITION_PERIODIC: KindInfo("position_periodic", "pp", (Term.SIN, Term.COS),
                                           "period_m", "m", "V", True),
    EffectKind.TIME_PERIODIC: KindInfo("time_periodic", "tp", (Term.SIN, Term.COS),
                                       "frequency_hz", "Hz", "V", True),
    EffectKind.POSITION_SPRING: KindInfo("position_spring", "spring", (Term.POSITION,), "", "", "V/m", False),
    EffectKind.FRICTION_ASYMMETRY: KindInfo("friction_asymmetry", "fa",
                                            (Term.ABS_VELOCITY, Term.ABS_COULOMB),
                                            "coulomb_slope_s_per_m", "s/m", "V", False),
    EffectKind.STRIBECK: KindInfo("stribeck", "stribeck", (Term.STRIBECK,), "velocity_scale_m_s", "m/s",
                                  "V", False),
    EffectKind.INPUT_DELAY: KindInfo("input_delay", "", (), "delay_s", "s", "", False),
    EffectKind.PARAMETER_DRIFT: KindInfo("parameter_drift", "", (), "time_s", "s", "", True),
    EffectKind.FRICTION_MAP: KindInfo("friction_map", "fm", (Term.COULOMB_MAP, Term.VISCOUS_MAP),
                                      "knot_m", "m", "V", False),
}
# terms whose column needs no parameter (BasisSpec.parameter must be 0)
PARAMETERLESS = frozenset({Term.POSITION, Term.ABS_VELOCITY})
# terms whose parameter is a position, of any sign (the others need parameter > 0)
SIGNED_PARAMETER = frozenset({Term.COULOMB_MAP, Term.VISCOUS_MAP})
MAP_TERMS = SIGNED_PARAMETER  # terms whose column is a hat of the set's knots (``map_knots``)
THETA_UNIT = {Term.POSITION: "V/m", Term.ABS_VELOCITY: "V*s/m", Term.VISCOUS_MAP: "V*s/m"}  # others: the kind's


def kind_named(name: str) -> EffectKind:
    """The kind called ``name`` (``position_periodic`` …); ConfigError naming the accepted ones."""
    for kind, info in KINDS.items():
        if info.name == name:
            return kind
    raise ConfigError(f"effect kind {name!r} is not known; accepted: "
                      + ", ".join(i.name for i in KINDS.values()))


def theta_unit(kind: EffectKind, term: Term) -> str:
    return THETA_UNIT.get(term, KINDS[kind].theta_unit)


def map_knots(parameters: Iterable[tuple[Term, float]]) -> tuple[float, ...]:
    """The knots of a set's friction map: the distinct parameters of its map terms, sorted."""
    return tuple(sorted({float(p) for term, p in parameters if term in MAP_TERMS}))


def hat(knots: tuple[float, ...], knot: float, y_m: float) -> float:
    """B_i(y) of the knot ``knot`` among ``knots`` (sorted): 1 at the knot, linear to 0 at its
    neighbours, held at 1 beyond an end knot; Σ over the knots is 1 at every y."""
    i = knots.index(knot)
    if y_m <= knot:
        if i == 0:
            return 1.0
        lo = knots[i - 1]
        return max(0.0, (y_m - lo) / (knot - lo))
    if i == len(knots) - 1:
        return 1.0
    hi = knots[i + 1]
    return max(0.0, (hi - y_m) / (hi - knot))


def phi(kind: EffectKind, term: Term, parameter: float, t_s: float, y_m: float,
        v_mps: float, knots: tuple[float, ...] = ()) -> float:
    """φ_k(t, y, ẏ) of one column (the force per unit θ_k the input must supply): what a
    ``BasisSpec`` of this kind, term and parameter means, for the law and for any reader.
    ``knots``: the set's friction-map knots (``map_knots``), needed by the map terms only."""
    p = parameter
    if term in MAP_TERMS:
        b = hat(knots or (p,), p, y_m)
        if term is Term.VISCOUS_MAP:
            return v_mps * b
        return (2.0 / math.pi) * math.atan(SF_SLOPE_S_PER_M * v_mps) * b
    if term in (Term.SIN, Term.COS):
        arg = 2.0 * math.pi * (y_m / p if kind is EffectKind.POSITION_PERIODIC else p * t_s)
        return math.sin(arg) if term is Term.SIN else math.cos(arg)
    if term is Term.POSITION:
        return y_m
    if term is Term.ABS_VELOCITY:
        return abs(v_mps)
    if term is Term.ABS_COULOMB:
        return abs((2.0 / math.pi) * math.atan(p * v_mps))
    if term is Term.STRIBECK:
        s_f = (2.0 / math.pi) * math.atan(SF_SLOPE_S_PER_M * v_mps)
        return s_f * math.exp(-(v_mps / p) ** 2)
    raise AssertionError(term)                 # every Term has its branch above


def term_named(name: str) -> Term:
    try:
        return Term[name.upper()]
    except KeyError:
        raise ConfigError(f"term {name!r} is not known; accepted: "
                          + ", ".join(t.name.lower() for t in Term)) from None
