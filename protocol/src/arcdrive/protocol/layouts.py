"""Every payload layout, declared once. All little-endian, no padding; the header comes first.

A record that repeats (a move, a telemetry sample, a θ entry, a config entry) follows its
message's head ``count`` times. Text fields are NUL-padded ASCII of fixed width, or
length-prefixed UTF-8 at the end of a payload.
"""
import struct

_ORIGIN = (  # first in every command, so intake reads it before decoding (budgets, priority)
    "Q"  # origin.daemon_id: Status.daemon_id of the daemon run addressed
    "Q"  # origin.session_id: the client's session; the header seq rises within it
)
ORIGIN = struct.Struct("<" + _ORIGIN)  # Hold, Stop, Enable, Disable, ResetEstimates, ClearFault, EmergencyStop

SINUSOID = struct.Struct(
    "<" + _ORIGIN +
    "d"  # amplitude_m
    "d"  # omega_rad_s
    "d"  # offset_m
    "d"  # duration_s
)
MOVE = struct.Struct(  # one move of a MoveSequence
    "<"
    "d"  # target_m
    "d"  # v_max_m_s
    "d"  # a_max_m_s2
    "d"  # dwell_s
)
MOVE_COMMAND = struct.Struct("<" + _ORIGIN + MOVE.format[1:])  # a Move on its own
MOVE_SEQUENCE_HEAD = struct.Struct(
    "<" + _ORIGIN +
    "B"  # count of MOVE records that follow, 1 … 64
)
SELECT_LAW = struct.Struct(
    "<" + _ORIGIN +
    "B"  # law: ControlLaw
)
LAW_EXTENSIONS_HEAD = struct.Struct(
    "<" + _ORIGIN +
    "B"  # count of BASIS_SPEC records that follow, 0 … 16
)
BASIS_SPEC = struct.Struct(
    "<"
    "B"  # kind: EffectKind
    "B"  # term: Term
    "d"  # parameter
    "d"  # theta0
    "d"  # theta_min
    "d"  # theta_max
    "d"  # rate
)
TELEMETRY_HEAD = struct.Struct(
    "<"
    "B"  # count N of TELEMETRY_SAMPLE records that follow, 1 … 250
)
TELEMETRY_SAMPLE = struct.Struct(
    "<"
    "I"  # cycle
    "d"  # t_s
    "d"  # y_d_m
    "d"  # y_m
    "d"  # e_m
    "d"  # u_v
    "d"  # p_m_s
    "H"  # flags: SampleFlags
)
ESTIMATES_HEAD = struct.Struct(
    "<"
    "d"  # t_s
    "B"  # count of THETA_ENTRY records that follow, 1 … 32
)
THETA_ENTRY = struct.Struct(
    "<"
    "16s"  # name, NUL-padded ASCII
    "16s"  # unit, NUL-padded ASCII
    "d"  # value (θ̂_i)
    "d"  # min (θ_i,min)
    "d"  # max (θ_i,max)
)
STATUS = struct.Struct(
    "<"
    "d"  # t_s
    "B"  # state: DriveState
    "I"  # faults: Fault
    "B"  # law: ControlLaw
    "d"  # stats.period_s
    "d"  # stats.jitter_s
    "I"  # stats.overruns
    "I"  # stats.missed_feedback
    "Q"  # stats.cycles
    "Q"  # daemon_id: which daemon run answered
)
HEARTBEAT = struct.Struct(
    "<"
    "d"  # t_s
    "B"  # state: DriveState
    "I"  # faults: Fault
)
DRIVE_COMMAND = struct.Struct(  # == CAN RPDO1 data
    "<"
    "H"  # controlword (0x6040)
    "i"  # target voltage (0x2100), µV
    "H"  # seq
)
DRIVE_FEEDBACK = struct.Struct(  # == CAN TPDO1 data
    "<"
    "H"  # statusword (0x6041)
    "i"  # position actual (0x6064), counts of 1 µm
    "H"  # seq: echo of the last DriveCommand.seq applied
)
EVENT_HEAD = struct.Struct(
    "<"
    "d"  # t_s
    "B"  # kind: EventKind
    "B"  # reason: Reason
    "I"  # faults: Fault
    "B"  # command: MessageType, 0 = none
    "I"  # command_seq
    "B"  # length of the UTF-8 text that follows, 0 … 200
)
QUERY = struct.Struct(
    "<"
    "Q"  # session_id: the asking client's session (query budgets)
    "B"  # topic: QueryTopic
)
CONFIG_REPLY_HEAD = struct.Struct(
    "<"
    "B"  # count of CONFIG_ENTRY records that follow, 0 … 64
)
CONFIG_ENTRY = struct.Struct(
    "<"
    "32s"  # key, NUL-padded ASCII
    "d"  # value
    "16s"  # unit, NUL-padded ASCII
)
ERROR_REPLY_HEAD = struct.Struct(
    "<"
    "B"  # reason: Reason (never OK)
    "B"  # request: MessageType, 0 = did not decode
    "I"  # request_seq
    "B"  # length of the UTF-8 text that follows, 0 … 200
)
