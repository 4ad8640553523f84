"""Law extensions: regressor columns an adaptive law adds to its design model (eq. 7, 20).

One ``BasisSpec`` per column; what each kind and term means is ``arcdrive.protocol.effects``.
Sent on cmd/control (``LawExtensions``, replaces the set; an empty set clears it) and returned
by a query (QueryTopic.EXTENSIONS) as the set the daemon runs.
"""
from dataclasses import dataclass

from arcdrive.protocol import limits as X
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.fields import Enum, Items, real, wire
from arcdrive.protocol.messages.commands import Origin, _origin

_THETA = (-X.THETA_ABS_MAX, X.THETA_ABS_MAX)


@dataclass(frozen=True, slots=True)
class BasisSpec:
    """u_a gains θ_k φ_k(t, y_d, ẏ_d); θ_k starts at theta0, adapts at rate, stays in
    [theta_min, theta_max] (eq. 29)."""

    kind: EffectKind = wire(Enum("B", EffectKind, "effect family (`effects.KINDS`)"))
    term: Term = wire(Enum("B", Term, "regressor term (SIN, COS: of 2π y/P for position_periodic, "
                           "of 2π f t for time_periodic, t the loop time; POSITION: y; "
                           "ABS_VELOCITY: |ẏ|; ABS_COULOMB: |S_f(ẏ)|; STRIBECK: "
                           "S_f(ẏ) exp(−(ẏ/v_s)²); COULOMB_MAP, VISCOUS_MAP: S_f(ẏ) B_i(y), "
                           "ẏ B_i(y), B_i the hat of knot y_i among the set's knots)",
                           note="one of the kind's terms (`InconsistentFields`)"))
    parameter: float = real("by term", -X.THETA_ABS_MAX, X.THETA_ABS_MAX,
                            "P (m), f (Hz), the slope of S_f (s/m), v_s (m/s), the knot y_i (m)",
                            note="> 0 where the term has one, any sign for a knot, 0 for POSITION "
                                 "and ABS_VELOCITY (`InconsistentFields`)")
    theta0: float = real("θ_k's", *_THETA, "θ̂_k(0)", note="theta_min ≤ theta0 ≤ theta_max")
    theta_min: float = real("θ_k's", *_THETA, "projection bound", note="< theta_max")
    theta_max: float = real("θ_k's", *_THETA, "projection bound")
    rate: float = real("", 0.0, X.THETA_ABS_MAX, "Γ_k (0: fixed compensation)")


@dataclass(frozen=True, slots=True)
class LawExtensions:
    """0 … EXTENSIONS_MAX specs, no two alike (kind, term, parameter)."""

    specs: tuple[BasisSpec, ...] = wire(Items(BasisSpec, "B", 0, X.EXTENSIONS_MAX,
                                              "columns, no two alike (kind, term, parameter)"))
    origin: Origin = _origin()  # as a command: who sent it (replay protection); 0 in a reply
