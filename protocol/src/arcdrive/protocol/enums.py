"""Every enumerated value that crosses the wire, as IntEnum / IntFlag with fixed integer ids.

Ids never change meaning within a schema version; a new member takes a new id. Decoders reject
ids and flag bits that are not listed here (``OutOfRange``), so both ends always agree.
"""
from enum import IntEnum, IntFlag


class MessageType(IntEnum):
    """Header byte 0: which message follows. Grouped by high nibble (see README, header)."""

    # 0x1_: trajectory commands
    SINUSOID = 0x10
    MOVE = 0x11
    MOVE_SEQUENCE = 0x12
    HOLD = 0x13
    STOP = 0x14
    # 0x2_: controller commands
    ENABLE = 0x20
    DISABLE = 0x21
    SELECT_LAW = 0x22
    RESET_ESTIMATES = 0x23
    CLEAR_FAULT = 0x24
    EMERGENCY_STOP = 0x25
    LAW_EXTENSIONS = 0x26
    # 0x3_: streams from the loop
    TELEMETRY = 0x30
    ESTIMATES = 0x31
    # 0x4_: health
    STATUS = 0x40
    HEARTBEAT = 0x41
    # 0x5_: cyclic drive exchange (same 8-byte payloads as RPDO1 / TPDO1)
    DRIVE_COMMAND = 0x50
    DRIVE_FEEDBACK = 0x51
    DRIVE_HORIZON = 0x52  # the split exchange (messages/horizon.py)
    DRIVE_HORIZON_FEEDBACK = 0x53
    # 0x6_: events
    EVENT = 0x60
    # 0x7_: queryables
    QUERY = 0x70
    CONFIG_REPLY = 0x71
    ERROR_REPLY = 0x7F


class DriveState(IntEnum):
    """CiA 402 power drive state machine (CiA 402-2, figure "state machine")."""

    NOT_READY = 0  # "Not ready to switch on": self test, no commands accepted
    SWITCH_ON_DISABLED = 1
    READY_TO_SWITCH_ON = 2
    SWITCHED_ON = 3
    OPERATION_ENABLED = 4  # the only state in which force is applied
    QUICK_STOP_ACTIVE = 5
    FAULT_REACTION_ACTIVE = 6
    FAULT = 7


class Fault(IntFlag):
    """Active faults as a bitmask (u32 on the wire). NONE means healthy."""

    NONE = 0
    FEEDBACK_WATCHDOG = 1 << 0  # no position feedback within the watchdog time
    STROKE_LIMIT = 1 << 1  # measured position outside the configured stroke
    SATURATION = 1 << 2  # command held at the voltage limit longer than allowed
    NON_FINITE_INPUT = 1 << 3  # NaN/inf reached the control law or the drive command
    EMERGENCY_STOP = 1 << 4  # an EmergencyStop command or a hardware e-stop
    DRIVE_FAULT = 1 << 5  # the drive reports FAULT in its statusword or sent EMCY
    OVERRUN = 1 << 6  # control cycles overran their period more than allowed
    TRACKING_ERROR = 1 << 7  # |e| beyond the configured following-error window
    ESTIMATE_DIVERGED = 1 << 8  # an adapted parameter hit its bound persistently
    COMMUNICATION = 1 << 9  # the drive link (CAN/zenoh) dropped frames or sequence numbers
    DUPLICATE_DRIVE = 1 << 10  # a second drive or twin holds the axis: feedback not trusted
    LAW_ERROR = 1 << 11  # the control law raised an error: that axis stopped, the others run
    COMMAND_HORIZON_EXHAUSTED = 1 << 12  # the drive ran out of horizon and stopped the axis itself


def fault_names(faults: int) -> str:
    """Active faults as a person reads them: "FEEDBACK_WATCHDOG, DRIVE_FAULT", or "none"."""
    names: list[str] = [f.name for f in Fault if f and f in Fault(faults)]  # type: ignore[misc]  # members have names
    unknown = int(faults) & ~sum(int(f) for f in Fault)
    return ", ".join(names + ([f"unknown bits 0x{unknown:x}"] if unknown else [])) or "none"


class SampleFlags(IntFlag):
    """Per-sample state bits in telemetry (u16 on the wire)."""

    NONE = 0
    ENABLED = 1 << 0  # drive in OPERATION_ENABLED, force applied
    SATURATED = 1 << 1  # u was clipped to the voltage limit this cycle
    PROJECTION_ACTIVE = 1 << 2  # the parameter projection (Xu & Yao, eq. 9) clipped an update
    FEEDBACK_STALE = 1 << 3  # y is not this row's own SYNC's: its answer missed its deadline
    TRAJECTORY_ACTIVE = 1 << 4  # a trajectory is running (not holding)
    FAULT = 1 << 5  # at least one Fault bit is active
    OVERRUN = 1 << 6  # this cycle overran its period
    NO_POSITION = 1 << 7  # no position measured since the daemon started: y_m, y_d_m and e_m
                          # hold 0, not a measurement (always with FEEDBACK_STALE)


class DriveSampleFlags(IntFlag):
    """How the drive ran one SYNC of the split exchange (u8 on the wire)."""

    NONE = 0
    ENABLED = 1 << 0  # OPERATION_ENABLED: the sample's u was applied
    OWN_STOP = 1 << 1  # no element for this SYNC: the drive's own deceleration to rest
    SATURATED = 1 << 2  # u was clipped to u_limit_v


class ControlLaw(IntEnum):
    """The control law the loop runs (SelectLaw, Status)."""

    DCARC1 = 1  # desired compensation ARC, Xu & Yao 2000, first design
    DCARC2 = 2  # second design (with the extra robust feedback term)
    PID = 3  # baseline for comparison


class EventKind(IntEnum):
    FAULT_RAISED = 1
    FAULT_CLEARED = 2
    COMMAND_ACCEPTED = 3
    COMMAND_REJECTED = 4
    SHUTDOWN = 5  # the daemon is stopping: the axis is walked to disabled at 0 V, any
                  # trajectory is abandoned (faults NONE, reason OK, no command)


class Reason(IntEnum):
    """Why a command was rejected or a query failed (Event, ErrorReply)."""

    OK = 0  # only with COMMAND_ACCEPTED and fault events
    MALFORMED = 1  # the bytes did not decode (the DecodeError text goes in ``text``)
    UNKNOWN_COMMAND = 2  # decoded, but not a command this key accepts
    NOT_ALLOWED_IN_STATE = 3  # e.g. a move while disabled
    FAULT_ACTIVE = 4  # clear the fault first
    OUT_OF_STROKE = 5  # the trajectory leaves the configured stroke
    INFEASIBLE = 6  # limits that cannot be met (v_max/a_max beyond config)
    BUSY = 7  # another command is being executed and cannot be preempted
    UNSUPPORTED = 8  # a valid request this build does not implement
    INTERNAL = 9  # a bug; the text says where
    REPLAYED = 10  # this session already sent that seq, or one far newer: a replay or a copy
    WRONG_DAEMON = 11  # addressed to another daemon, or to an earlier run of this one
    NO_SESSION = 12  # sent over the network without a client session (Origin.session_id = 0)


class QueryTopic(IntEnum):
    """What a Query asks for; the reply is the named message or an ErrorReply."""

    STATUS = 1  # reply: Status
    CONFIG = 2  # reply: ConfigReply
    ESTIMATES = 3  # reply: Estimates
    EXTENSIONS = 4  # reply: LawExtensions (the set the law runs)
