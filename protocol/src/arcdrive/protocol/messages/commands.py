"""Commands a client sends to an axis: trajectories and controller actions.

Positions in metres, times in seconds. A trajectory command replaces the running one; the
daemon answers each command with an Event (COMMAND_ACCEPTED or COMMAND_REJECTED + Reason).
"""
from dataclasses import dataclass

from arcdrive.protocol.enums import ControlLaw


@dataclass(frozen=True, slots=True)
class Sinusoid:
    """y_d(t) = offset_m + amplitude_m · sin(omega_rad_s · t) for duration_s, then hold."""

    amplitude_m: float  # 0 ≤ a, and |offset| + a ≤ POSITION_MAX_M
    omega_rad_s: float  # 0 < ω ≤ OMEGA_MAX_RAD_S
    offset_m: float
    duration_s: float  # 0 < duration ≤ TIME_MAX_S


@dataclass(frozen=True, slots=True)
class Move:
    """Point-to-point move to target_m with velocity/acceleration limits, then dwell_s at rest."""

    target_m: float
    v_max_m_s: float  # > 0
    a_max_m_s2: float  # > 0
    dwell_s: float = 0.0  # ≥ 0: time held at the target before the next move of a sequence


@dataclass(frozen=True, slots=True)
class MoveSequence:
    """Moves executed one after the other (1 … MOVES_MAX)."""

    moves: tuple[Move, ...]


@dataclass(frozen=True, slots=True)
class Hold:
    """Hold the current desired position (y_d frozen, velocity and acceleration zero)."""


@dataclass(frozen=True, slots=True)
class Stop:
    """Stop the running trajectory with its own deceleration limit, then hold."""


@dataclass(frozen=True, slots=True)
class Enable:
    """Bring the drive to OPERATION_ENABLED and close the loop at the current position."""


@dataclass(frozen=True, slots=True)
class Disable:
    """Ramp the force to zero and take the drive to SWITCH_ON_DISABLED."""


@dataclass(frozen=True, slots=True)
class SelectLaw:
    """Choose the control law; accepted only while disabled."""

    law: ControlLaw


@dataclass(frozen=True, slots=True)
class ResetEstimates:
    """Put θ̂ back to its configured initial value θ̂(0)."""


@dataclass(frozen=True, slots=True)
class ClearFault:
    """Acknowledge the faults (CiA 402 fault reset); the drive returns to SWITCH_ON_DISABLED."""


@dataclass(frozen=True, slots=True)
class EmergencyStop:
    """Zero force and quick stop now, from any state; raises Fault.EMERGENCY_STOP."""
