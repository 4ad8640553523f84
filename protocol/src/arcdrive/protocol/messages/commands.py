"""Commands a client sends to an axis: trajectories and controller actions.

Positions in metres, times in seconds. A trajectory command replaces the running one; the
daemon answers each command with an Event (COMMAND_ACCEPTED or COMMAND_REJECTED + Reason).

Every command carries its ``Origin``: the daemon it is meant for and the client session that
sent it. With the header's seq (one counter per session, rising) it makes a captured command
worthless later: the daemon refuses a seq it has seen from that session (REPLAYED) and a
command addressed to another daemon or an earlier run of it (WRONG_DAEMON).
"""
from dataclasses import dataclass

from arcdrive.protocol import limits as X
from arcdrive.protocol.enums import ControlLaw
from arcdrive.protocol.fields import Enum, Items, Sub, integer, real, wire


@dataclass(frozen=True, slots=True)
class Origin:
    """Who sent a command, and to which daemon. Zero only in process (composer, tests)."""

    daemon_id: int = integer("Q", "`Status.daemon_id` of the daemon run addressed; 0 = none "
                             "(accepted only for EmergencyStop, Disable, Stop)", default=0)
    session_id: int = integer("Q", "the client's session, random; its header seqs rise by one "
                              "per command", note="≠ 0 over the network", default=0)


IN_PROCESS = Origin()


def _origin():  # a new dataclasses.Field per class: dataclass() writes into it
    return wire(Sub(Origin, "who sent it, to which daemon", lead=True), IN_PROCESS)


@dataclass(frozen=True, slots=True)
class Sinusoid:
    """y_d(t) = offset_m + amplitude_m · sin(omega_rad_s · t) for duration_s, then hold."""

    amplitude_m: float = real("m", 0.0, X.POSITION_MAX_M, "amplitude",
                              note="and |offset| + amplitude ≤ 10 (`InconsistentFields`)")
    omega_rad_s: float = real("rad/s", 0.0, X.OMEGA_MAX_RAD_S, "angular frequency", lo_open=True,
                              note="(2π·1250: the Nyquist frequency of 2.5 kHz)")
    offset_m: float = real("m", -X.POSITION_MAX_M, X.POSITION_MAX_M, "centre position")
    duration_s: float = real("s", 0.0, X.TIME_MAX_S, "how long to run", lo_open=True)
    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class Move:
    """Point-to-point move to target_m with velocity/acceleration limits, then dwell_s at rest."""

    target_m: float = real("m", -X.POSITION_MAX_M, X.POSITION_MAX_M, "target position")
    v_max_m_s: float = real("m/s", 0.0, X.VELOCITY_MAX_M_S, "velocity limit", lo_open=True)
    a_max_m_s2: float = real("m/s^2", 0.0, X.ACCEL_MAX_M_S2, "acceleration limit", lo_open=True)
    dwell_s: float = real("s", 0.0, X.TIME_MAX_S, "time at rest at the target before the next "
                          "move of a sequence", note="default 0", default=0.0)
    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class MoveSequence:
    """Moves executed one after the other (1 … MOVES_MAX)."""

    moves: tuple[Move, ...] = wire(Items(Move, "B", 1, X.MOVES_MAX,
                                         "moves, each without an origin of its own",
                                         omit=("origin",)))
    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class Hold:
    """Hold the current desired position (y_d frozen, velocity and acceleration zero)."""

    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class Stop:
    """Stop the running trajectory with its own deceleration limit, then hold."""

    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class Enable:
    """Bring the drive to OPERATION_ENABLED and close the loop at the current position."""

    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class Disable:
    """Ramp the force to zero and take the drive to SWITCH_ON_DISABLED."""

    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class SelectLaw:
    """Choose the control law; accepted only while disabled."""

    law: ControlLaw = wire(Enum("B", ControlLaw, "the law to run"))
    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class ResetEstimates:
    """Put θ̂ back to its configured initial value θ̂(0)."""

    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class ClearFault:
    """Acknowledge the faults (CiA 402 fault reset); the drive returns to SWITCH_ON_DISABLED."""

    origin: Origin = _origin()


@dataclass(frozen=True, slots=True)
class EmergencyStop:
    """Zero force and quick stop now, from any state; raises Fault.EMERGENCY_STOP."""

    origin: Origin = _origin()
