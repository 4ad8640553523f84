"""Commands a client sends to an axis: trajectories and controller actions.

Positions in metres, times in seconds. A trajectory command replaces the running one; the
daemon answers each command with an Event (COMMAND_ACCEPTED or COMMAND_REJECTED + Reason).

Every command carries its ``Origin``: the daemon it is meant for and the client session that
sent it. With the header's seq (one counter per session, rising) it makes a captured command
worthless later: the daemon refuses a seq it has seen from that session (REPLAYED) and a
command addressed to another daemon or an earlier run of it (WRONG_DAEMON).
"""
from dataclasses import dataclass

from arcdrive.protocol.enums import ControlLaw


@dataclass(frozen=True, slots=True)
class Origin:
    """Who sent a command, and to which daemon. Zero only in process (composer, tests)."""

    daemon_id: int = 0  # u64, Status.daemon_id of the daemon run addressed
    session_id: int = 0  # u64, random per client session; the header seq rises within it


IN_PROCESS = Origin()


@dataclass(frozen=True, slots=True)
class Sinusoid:
    """y_d(t) = offset_m + amplitude_m · sin(omega_rad_s · t) for duration_s, then hold."""

    amplitude_m: float  # 0 ≤ a, and |offset| + a ≤ POSITION_MAX_M
    omega_rad_s: float  # 0 < ω ≤ OMEGA_MAX_RAD_S
    offset_m: float
    duration_s: float  # 0 < duration ≤ TIME_MAX_S
    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class Move:
    """Point-to-point move to target_m with velocity/acceleration limits, then dwell_s at rest."""

    target_m: float
    v_max_m_s: float  # > 0
    a_max_m_s2: float  # > 0
    dwell_s: float = 0.0  # ≥ 0: time held at the target before the next move of a sequence
    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class MoveSequence:
    """Moves executed one after the other (1 … MOVES_MAX)."""

    moves: tuple[Move, ...]
    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class Hold:
    """Hold the current desired position (y_d frozen, velocity and acceleration zero)."""

    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class Stop:
    """Stop the running trajectory with its own deceleration limit, then hold."""

    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class Enable:
    """Bring the drive to OPERATION_ENABLED and close the loop at the current position."""

    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class Disable:
    """Ramp the force to zero and take the drive to SWITCH_ON_DISABLED."""

    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class SelectLaw:
    """Choose the control law; accepted only while disabled."""

    law: ControlLaw
    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class ResetEstimates:
    """Put θ̂ back to its configured initial value θ̂(0)."""

    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class ClearFault:
    """Acknowledge the faults (CiA 402 fault reset); the drive returns to SWITCH_ON_DISABLED."""

    origin: Origin = IN_PROCESS


@dataclass(frozen=True, slots=True)
class EmergencyStop:
    """Zero force and quick stop now, from any state; raises Fault.EMERGENCY_STOP."""

    origin: Origin = IN_PROCESS
