"""The 8-byte header in front of every zenoh payload (little-endian, like CANopen)."""
import struct
from typing import NamedTuple

# bump on any change of a layout or of a field's meaning. 4: a drive's answer carries the start
# of the trajectory it holds; 3: a horizon element carries g; 2: commands carry their Origin,
# Query its session, Status its daemon
SCHEMA_VERSION = 4

HEADER = struct.Struct(
    "<"
    "B"  # message type: arcdrive.protocol.enums.MessageType
    "B"  # schema version: SCHEMA_VERSION
    "H"  # payload length in bytes, not counting this header
    "I"  # sequence number: per publisher and key, +1 per message, wraps at 2**32
)
HEADER_SIZE = HEADER.size  # 8
SEQ_MAX = 0xFFFF_FFFF


class Header(NamedTuple):
    type_id: int
    version: int
    payload_length: int
    seq: int
