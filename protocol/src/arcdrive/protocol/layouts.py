"""Every payload layout, derived from the messages' field tables. All little-endian, no
padding; the header comes first.

A record that repeats (a move, a telemetry sample, a θ entry, a config entry) follows its
message's head ``count`` times. Text fields are NUL-padded ASCII of fixed width, or
length-prefixed UTF-8 at the end of a payload. The bytes of each field are its row's struct
code (``fields``); this module only joins them.
"""
import struct

from arcdrive.protocol import messages as m
from arcdrive.protocol.fields import Items, tail, wire_fields


def layout(cls: type, omit: tuple[str, ...] = ()) -> struct.Struct:
    """The fixed part of ``cls``: its fields, then the count or text length of its tail."""
    end = tail(cls)
    code = "" if end is None else end.count_code if isinstance(end, Items) else end.length_code
    return struct.Struct("<" + "".join(f.code for f in wire_fields(cls, omit)) + code)


def item(cls: type) -> struct.Struct:
    """One repeated record of ``cls``'s tail (a Telemetry's sample)."""
    end = tail(cls)
    assert isinstance(end, Items), cls
    return layout(end.cls, end.omit)


ORIGIN = layout(m.Origin)  # Hold, Stop, Enable, Disable, ResetEstimates, ClearFault, EmergencyStop
SINUSOID = layout(m.Sinusoid)
MOVE = item(m.MoveSequence)  # one move of a MoveSequence (no origin of its own)
MOVE_COMMAND = layout(m.Move)  # a Move on its own
MOVE_SEQUENCE_HEAD = layout(m.MoveSequence)
SELECT_LAW = layout(m.SelectLaw)
LAW_EXTENSIONS_HEAD = layout(m.LawExtensions)
BASIS_SPEC = item(m.LawExtensions)
TELEMETRY_HEAD = layout(m.Telemetry)
TELEMETRY_SAMPLE = item(m.Telemetry)
ESTIMATES_HEAD = layout(m.Estimates)
THETA_ENTRY = item(m.Estimates)
STATUS = layout(m.Status)
HEARTBEAT = layout(m.Heartbeat)
DRIVE_COMMAND = layout(m.DriveCommand)  # == CAN RPDO1 data
DRIVE_FEEDBACK = layout(m.DriveFeedback)  # == CAN TPDO1 data
EVENT_HEAD = layout(m.Event)
QUERY = layout(m.Query)
CONFIG_REPLY_HEAD = layout(m.ConfigReply)
CONFIG_ENTRY = item(m.ConfigReply)
ERROR_REPLY_HEAD = layout(m.ErrorReply)
