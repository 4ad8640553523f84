"""Raw CAN frames of the cyclic path, sans-IO: data bytes in and out, no bus.

Per SYNC (COB-ID 0x80, period 0x1006 = 400 µs) the drive samples its encoder and sends TPDO1;
the controller answers with RPDO1, which the drive applies at the next SYNC (transmission type
1 both ways). Layouts are the DriveCommand / DriveFeedback payloads of the zenoh codec, so a
virtual drive speaks the same bytes over either transport (see arcdrive.dbc).
"""
import struct
from dataclasses import dataclass

from arcdrive.protocol import layouts
from arcdrive.protocol.checks import ENCODING
from arcdrive.protocol.errors import ConfigError, EncodeError, WrongLength
from arcdrive.protocol.messages import DriveCommand, DriveFeedback
from arcdrive.protocol.payloads import CODECS, TYPE_OF
from arcdrive.protocol.shapes import Fixed

NMT_COB_ID = 0x000
SYNC_COB_ID = 0x080
EMCY_BASE = 0x080  # + node id
TPDO1_BASE = 0x180  # + node id: drive → controller
RPDO1_BASE = 0x200  # + node id: controller → drive
HEARTBEAT_BASE = 0x700  # + node id (NMT error control)

RPDO1 = layouts.DRIVE_COMMAND  # controlword u16, target voltage i32 µV (0x2100), seq u16
TPDO1 = layouts.DRIVE_FEEDBACK  # statusword u16, position actual i32 counts (0x6064), seq u16
EMCY = struct.Struct(
    "<"
    "H"  # emergency error code (CiA 301 / 402), 0x0000 = error reset
    "B"  # error register (0x1001)
    "5s"  # manufacturer-specific error field
)

# Emergency error codes the arcdrive drive sends (CiA 301 / CiA 402 code ranges)
EMCY_NO_ERROR = 0x0000
EMCY_GENERIC = 0x1000
EMCY_OVER_VOLTAGE = 0x3210  # DC link over-voltage
EMCY_SENSOR = 0x7300  # encoder / position sensor
EMCY_RPDO_TIMEOUT = 0x8250  # no RPDO1 for longer than the command watchdog
EMCY_FOLLOWING_ERROR = 0x8611
EMCY_STROKE_LIMIT = 0xFF01  # manufacturer-specific: position outside 0x2110 / 0x2111


def cob_id(base: int, node: int) -> int:
    if isinstance(node, bool) or not isinstance(node, int) or not 1 <= node <= 127:
        raise ConfigError(f"CANopen node id {node!r} is not accepted: use 1 … 127")
    return base + node


def rpdo1_id(node: int) -> int:
    return cob_id(RPDO1_BASE, node)


def tpdo1_id(node: int) -> int:
    return cob_id(TPDO1_BASE, node)


def emcy_id(node: int) -> int:
    return cob_id(EMCY_BASE, node)


def _data(data: bytes | bytearray | memoryview, size: int, what: str) -> bytes:
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise WrongLength(f"{what}: expected bytes, got {type(data).__name__}")
    if len(data) != size:
        raise WrongLength(f"{what} data is {len(data)} bytes; exactly {size} are accepted")
    return bytes(data)


def _encode(pdo: str, cls: type, message: object) -> bytes:
    """The PDO's 8 data bytes: the zenoh payload of the one message class it carries."""
    if type(message) is not cls:
        raise EncodeError(f"{pdo} carries a {cls.__name__}, got {type(message).__name__}")
    return CODECS[TYPE_OF[cls]].encode(message, ENCODING)


def _decode(pdo: str, cls: type, data: bytes | bytearray | memoryview):
    codec: Fixed = CODECS[TYPE_OF[cls]]  # type: ignore[assignment]  # a PDO's message is fixed-size
    return codec.decode(_data(data, codec.layout.size, pdo))


def encode_rpdo1(command: DriveCommand) -> bytes:
    """8 data bytes; u_v is rounded to the nearest µV. EncodeError if out of range."""
    return _encode("RPDO1", DriveCommand, command)


def decode_rpdo1(data: bytes | bytearray | memoryview) -> DriveCommand:
    return _decode("RPDO1", DriveCommand, data)


def encode_tpdo1(feedback: DriveFeedback) -> bytes:
    return _encode("TPDO1", DriveFeedback, feedback)


def decode_tpdo1(data: bytes | bytearray | memoryview) -> DriveFeedback:
    """Raises a DecodeError subclass (e.g. a statusword that is no CiA 402 state)."""
    return _decode("TPDO1", DriveFeedback, data)


@dataclass(frozen=True, slots=True)
class Emergency:
    error_code: int  # u16
    error_register: int  # u8, 0x1001
    vendor: bytes = bytes(5)  # exactly 5 bytes


def encode_emcy(emcy: Emergency) -> bytes:
    try:
        if type(emcy.vendor) is not bytes or len(emcy.vendor) != 5:
            raise struct.error("vendor must be exactly 5 bytes")
        return EMCY.pack(emcy.error_code, emcy.error_register, emcy.vendor)
    except (struct.error, AttributeError) as err:
        raise EncodeError(f"EMCY cannot be encoded ({err}); error_code u16, error_register "
                          "u8, vendor 5 bytes are accepted") from None


def decode_emcy(data: bytes | bytearray | memoryview) -> Emergency:
    """Any 8 bytes are a valid EMCY; code 0x0000 with register ≠ 0 reports errors remaining."""
    code, register, vendor = EMCY.unpack(_data(data, EMCY.size, "EMCY"))
    return Emergency(code, register, vendor)
