"""Law extensions: regressor columns an adaptive law adds to its design model (eq. 7, 20).

One ``BasisSpec`` per column; what each kind and term means is ``arcdrive.protocol.effects``.
Sent on cmd/control (``LawExtensions``, replaces the set; an empty set clears it) and returned
by a query (QueryTopic.EXTENSIONS) as the set the daemon runs.
"""
from dataclasses import dataclass

from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.messages.commands import IN_PROCESS, Origin


@dataclass(frozen=True, slots=True)
class BasisSpec:
    """u_a gains θ_k φ_k(t, y_d, ẏ_d); θ_k starts at theta0, adapts at rate, stays in
    [theta_min, theta_max] (eq. 29)."""

    kind: EffectKind
    term: Term  # one of KINDS[kind].terms
    parameter: float  # period_m, frequency_hz, slope (s/m) or v_s (m/s); 0 for POSITION, ABS_VELOCITY
    theta0: float  # θ_k(0), in [theta_min, theta_max]
    theta_min: float
    theta_max: float  # > theta_min
    rate: float  # Γ_k ≥ 0 (0: fixed compensation)


@dataclass(frozen=True, slots=True)
class LawExtensions:
    """0 … EXTENSIONS_MAX specs, no two alike (kind, term, parameter)."""

    specs: tuple[BasisSpec, ...]
    origin: Origin = IN_PROCESS  # as a command: who sent it (replay protection); 0 in a reply
