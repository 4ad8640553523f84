"""Zenoh payloads: ``encode(message, seq)`` → bytes and ``decode(bytes)`` → ``Envelope``.

Sans-IO: no zenoh import; the caller publishes the bytes. ``decode`` raises only
DecodeError subclasses, whatever it is given.
"""
import struct
from typing import NamedTuple

from arcdrive.protocol.checks import DECODING, ENCODING
from arcdrive.protocol.enums import MessageType
from arcdrive.protocol.errors import (
    DecodeError, EncodeError, UnknownMessageType, UnsupportedVersion, WrongLength,
)
from arcdrive.protocol.header import HEADER, HEADER_SIZE, SCHEMA_VERSION, SEQ_MAX, Header
from arcdrive.protocol.can.horizon import HorizonFrame
from arcdrive.protocol.messages import DriveHorizon, Message
from arcdrive.protocol.fastpath import RealItemsArray
from arcdrive.protocol.payloads import CODECS, TYPE_OF

_PAYLOAD_MAX = 0xFFFF


class Envelope(NamedTuple):
    """A decoded payload: the header's sequence number and the message."""

    seq: int
    message: Message


def message_type(message: Message) -> MessageType:
    """The MessageType id of a message instance; EncodeError for anything else."""
    try:
        return TYPE_OF[type(message)]
    except KeyError:
        raise EncodeError(f"{type(message).__name__} is not an arcdrive message; accepted: "
                          + ", ".join(c.__name__ for c in TYPE_OF)) from None


def encode(message: Message, seq: int = 0) -> bytes:
    """Header + payload. EncodeError if a field is NaN, ±inf, out of range or inconsistent."""
    type_id = message_type(message)
    if isinstance(seq, bool) or not isinstance(seq, int) or not 0 <= seq <= SEQ_MAX:
        raise EncodeError(f"seq = {seq!r}; an int in [0, {SEQ_MAX}] is required")
    try:
        payload = CODECS[type_id].encode(message, ENCODING)
    except (struct.error, TypeError, AttributeError, OverflowError) as err:
        raise EncodeError(f"{type(message).__name__} cannot be encoded: {err}") from err
    if len(payload) > _PAYLOAD_MAX:  # unreachable with the current limits; kept as a guard
        raise EncodeError(f"payload of {len(payload)} bytes exceeds {_PAYLOAD_MAX}")
    return HEADER.pack(type_id, SCHEMA_VERSION, len(payload), seq) + payload


def decode_header(data: bytes | bytearray | memoryview) -> Header:
    """The header alone, checked: version, type id and the total length it declares."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise WrongLength(f"expected bytes, got {type(data).__name__}")
    if len(data) < HEADER_SIZE:
        raise WrongLength(f"{len(data)} bytes is shorter than the {HEADER_SIZE}-byte header")
    header = Header(*HEADER.unpack_from(data))
    if header.version != SCHEMA_VERSION:
        raise UnsupportedVersion(f"schema version {header.version}; this library decodes "
                                 f"version {SCHEMA_VERSION} only")
    if header.type_id not in CODECS:
        raise UnknownMessageType(
            f"message type 0x{header.type_id:02X} is not defined in schema version "
            f"{SCHEMA_VERSION}; known: " + ", ".join(f"0x{t:02X} {t.name}" for t in CODECS))
    if len(data) != HEADER_SIZE + header.payload_length:
        raise WrongLength(f"header declares {header.payload_length} payload bytes, "
                          f"{len(data) - HEADER_SIZE} follow it")
    return header


def decode(data: bytes | bytearray | memoryview) -> Envelope:
    """Check and decode one payload. Raises only DecodeError subclasses."""
    header = decode_header(data)
    payload = bytes(memoryview(data)[HEADER_SIZE:])
    try:
        message = CODECS[MessageType(header.type_id)].decode(payload)
    except DecodeError:
        raise
    except Exception as err:  # a bug, not bad input: still no foreign exception escapes
        raise DecodeError(f"internal decoder error on {MessageType(header.type_id).name}: "
                          f"{type(err).__name__}: {err}") from err
    return Envelope(header.seq, message)


def horizon_columns(data: bytes) -> tuple[DriveHorizon, tuple] | None:
    """A well-formed DriveHorizon as the message without its elements and the elements'
    columns, after every check ``decode`` makes; None for anything else (``decode`` then says
    what it is). The drive's hot path: no element objects are built."""
    if len(data) < HEADER_SIZE or data[0] != MessageType.DRIVE_HORIZON:
        return None
    try:
        decode_header(data)
    except DecodeError:
        return None
    shape = CODECS[MessageType.DRIVE_HORIZON]
    assert isinstance(shape, RealItemsArray) and shape.record.check is not None
    taken = shape.columns(bytes(memoryview(data)[HEADER_SIZE:]))
    if taken is None:
        return None
    head, cols = taken
    msg = DriveHorizon(**head, elements=())
    try:
        shape.record.check(msg, DECODING)
    except DecodeError:
        return None
    return msg, cols


def encode_frame(frame: HorizonFrame, seq: int = 0) -> bytes:
    """``encode(frame.message(), seq)`` without building the element objects: the same bytes,
    the same checks (anything wrong goes the generic way, which names it)."""
    shape = CODECS[MessageType.DRIVE_HORIZON]
    assert isinstance(shape, RealItemsArray)
    if isinstance(seq, bool) or not isinstance(seq, int) or not 0 <= seq <= SEQ_MAX:
        raise EncodeError(f"seq = {seq!r}; an int in [0, {SEQ_MAX}] is required")
    payload = shape.encode_flat(frame.head, frame.flat, ENCODING)
    if payload is None:
        return encode(frame.message(), seq)
    return HEADER.pack(MessageType.DRIVE_HORIZON, SCHEMA_VERSION, len(payload), seq) + payload
