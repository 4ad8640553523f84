"""Each kind of bad input raises its own exception class, with a message that says what."""
import math
import struct

import pytest

from arcdrive.protocol import codec, layouts, samples
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import ControlLaw, EventKind, Fault, Reason, SampleFlags
from arcdrive.protocol.errors import (
    ArcdriveError, DecodeError, EncodeError, InconsistentFields, InvalidText, NonFiniteValue,
    OutOfRange, UnknownMessageType, UnsupportedVersion, WrongLength,
)
from arcdrive.protocol.fields import wire_fields
from arcdrive.protocol.header import HEADER

MOVE = codec.encode(m.Move(0.02, 0.1, 1.0), 3)
F = 8 + 16  # first field of a Move: after the header and the origin (daemon_id, session_id)


def patch(data: bytes, offset: int, fmt: str, value) -> bytes:
    b = bytearray(data)
    struct.pack_into(fmt, b, offset, value)
    return bytes(b)


def test_error_classes_sit_under_the_root_and_valueerror():
    for cls in (WrongLength, UnknownMessageType, UnsupportedVersion, NonFiniteValue,
                OutOfRange, InconsistentFields, InvalidText):
        assert issubclass(cls, DecodeError) and issubclass(cls, ArcdriveError)
        assert issubclass(cls, ValueError)


@pytest.mark.parametrize("data, cls, words", [
    (MOVE[:5], WrongLength, "8-byte header"),
    (MOVE + b"x", WrongLength, "declares 48"),
    (b"\x55" + MOVE[1:], UnknownMessageType, "0x55"),
    (MOVE[:1] + b"\x07" + MOVE[2:], UnsupportedVersion, "version 7"),
    (patch(MOVE, F, "<d", math.nan), NonFiniteValue, "target_m"),
    (patch(MOVE, F + 16, "<d", -math.inf), NonFiniteValue, "a_max_m_s2"),
    (patch(MOVE, F, "<d", 11.0), OutOfRange, "[-10.0, 10.0]"),
    (patch(MOVE, F + 8, "<d", 0.0), OutOfRange, "v_max_m_s"),
])
def test_header_and_field_errors(data, cls, words):
    with pytest.raises(cls, match=None) as info:
        codec.decode(data)
    assert words in str(info.value)


def test_wrong_input_type_is_wrong_length_not_type_error():
    with pytest.raises(WrongLength):
        codec.decode("not bytes")  # type: ignore[arg-type]


def test_telemetry_count_must_match_length():
    data = bytearray(codec.encode(samples.telemetry(4), 1))
    data[8] = 5
    with pytest.raises(InconsistentFields, match="count = 5 needs"):
        codec.decode(bytes(data))
    data[8] = 0
    with pytest.raises(OutOfRange, match="1 … 250"):
        codec.decode(bytes(data))


SAMPLE_BYTES = layouts.TELEMETRY_SAMPLE.size


def _offset(name: str) -> int:
    """Where field ``name`` starts inside one telemetry sample."""
    codes = [r.code for r in wire_fields(m.TelemetrySample)]
    k = [r.name for r in wire_fields(m.TelemetrySample)].index(name)
    return struct.calcsize("<" + "".join(codes[:k]))


def test_telemetry_time_must_increase():
    s = samples.telemetry(3).samples
    bad = m.Telemetry((s[0], s[2], s[1]))
    with pytest.raises(EncodeError, match="must increase"):
        codec.encode(bad)
    good = bytearray(codec.encode(m.Telemetry(s)))
    second_t = 8 + 1 + SAMPLE_BYTES + _offset("t_s")  # header, count, first sample, in the second
    struct.pack_into("<d", good, second_t, s[0].t_s)
    with pytest.raises(InconsistentFields, match="samples\\[1\\].t_s"):
        codec.decode(bytes(good))


@pytest.mark.parametrize("column, value, cls", [
    (1, math.nan, NonFiniteValue), (3, 11.0, OutOfRange), (5, 1000.0, OutOfRange),
])
def test_telemetry_fast_path_still_names_the_field(column, value, cls):
    data = bytearray(codec.encode(samples.telemetry(50), 1))
    field = ["cycle", "t_s", "y_d_m", "y_m", "e_m", "u_v", "p_m_s"][column]
    struct.pack_into("<d", data, 8 + 1 + SAMPLE_BYTES * 30 + _offset(field), value)
    with pytest.raises(cls, match=field):
        codec.decode(bytes(data))


def test_telemetry_flags_outside_the_mask():
    data = bytearray(codec.encode(samples.telemetry(2), 1))
    struct.pack_into("<H", data, 8 + 1 + _offset("flags"), 0x8000)
    with pytest.raises(OutOfRange, match="SampleFlags"):
        codec.decode(bytes(data))


def theta(value=0.5, lo=0.0, hi=1.0, name="M", unit="V*s^2/m"):
    return m.ThetaEntry(name, unit, value, lo, hi)


@pytest.mark.parametrize("entries, words", [
    ((theta(value=2.0),), "outside its own bounds"),
    ((theta(lo=2.0, hi=1.0, value=1.5),), "min 2.0 > max 1.0"),
    ((theta(), theta()), "repeated: M"),
])
def test_estimates_consistency(entries, words):
    msg = m.Estimates(1.0, entries)
    with pytest.raises(EncodeError, match=words):
        codec.encode(msg)
    ok = codec.encode(m.Estimates(1.0, tuple(theta(name=f"t{i}") for i in range(len(entries)))))
    raw = bytearray(ok)
    for i, e in enumerate(entries):  # write the bad entries over valid ones
        struct.pack_into("<16s16sddd", raw, 8 + 9 + 56 * i, e.name.encode(), e.unit.encode(),
                         e.value, e.min, e.max)
    with pytest.raises(InconsistentFields, match=words):
        codec.decode(bytes(raw))


def test_theta_length_is_variable_up_to_32():
    many = m.Estimates(0.0, tuple(theta(name=f"theta_{i}") for i in range(32)))
    assert codec.decode(codec.encode(many)).message == many
    with pytest.raises(EncodeError, match="1 … 32"):
        codec.encode(m.Estimates(0.0, tuple(theta(name=f"theta_{i}") for i in range(33))))


@pytest.mark.parametrize("raw, words", [
    (b"M\0\0x" + bytes(12), "must all be NUL"),
    (b"\xc3\xa9" + bytes(14), "not ASCII"),
    (b"1abc" + bytes(12), "does not match"),
])
def test_theta_name_text_errors(raw, words):
    data = bytearray(codec.encode(m.Estimates(1.0, (theta(),))))
    data[17:33] = raw
    with pytest.raises(InvalidText, match=words):
        codec.decode(bytes(data))


def test_event_text_must_be_utf8_and_consistent():
    ev = m.Event(1.0, EventKind.COMMAND_REJECTED, Reason.BUSY, text="ab")
    data = bytearray(codec.encode(ev))
    data[-2:] = b"\xff\xfe"
    with pytest.raises(InvalidText, match="UTF-8"):
        codec.decode(bytes(data))
    with pytest.raises(EncodeError, match="reason other than OK"):
        codec.encode(m.Event(1.0, EventKind.COMMAND_REJECTED, Reason.OK))
    with pytest.raises(EncodeError, match="faults ≠ NONE"):
        codec.encode(m.Event(1.0, EventKind.FAULT_RAISED))
    with pytest.raises(EncodeError, match="at most 200"):
        codec.encode(m.Event(1.0, EventKind.FAULT_RAISED, faults=Fault.OVERRUN, text="x" * 201))


@pytest.mark.parametrize("msg, words", [
    (m.Move(math.nan, 0.1, 1.0), "target_m is nan"),
    (m.Move(0.0, math.inf, 1.0), "v_max_m_s is inf"),
    (m.Move(0.0, 0.1, 1.0, -1.0), "dwell_s"),
    (m.Move("0.1", 0.1, 1.0), "must be a float"),  # type: ignore[arg-type]
    (m.Sinusoid(6.0, 1.0, 5.0, 1.0), "|offset_m| + amplitude_m"),
    (m.SelectLaw(7), "not a ControlLaw"),  # type: ignore[arg-type]
    (m.DriveCommand(1, 0x0F, 100.5), "u_v"),
    (m.DriveCommand(70000, 0x0F, 0.0), "seq"),
    (m.MoveSequence(()), "1 … 64"),
    (m.Telemetry((m.TelemetrySample(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0x4000),)), "SampleFlags"),
    (m.ErrorReply(Reason.OK), "reason other than OK"),
])
def test_encode_rejects_bad_fields(msg, words):
    with pytest.raises(EncodeError) as info:
        codec.encode(msg)
    assert words in str(info.value)


def test_encode_rejects_non_messages_and_bad_seq():
    with pytest.raises(EncodeError, match="not an arcdrive message"):
        codec.encode(object())  # type: ignore[arg-type]
    with pytest.raises(EncodeError, match="seq"):
        codec.encode(m.Hold(), -1)
    with pytest.raises(EncodeError, match="seq"):
        codec.encode(m.Hold(), 2**32)


def test_drive_command_rounds_to_the_microvolt():
    data = codec.encode(m.DriveCommand(1, 0x0F, 0.0012344))
    assert struct.unpack_from("<i", data, 10)[0] == 1234
    assert codec.decode(data).message.u_v == 0.001234


def test_status_round_trip_keeps_enums_typed():
    st = samples.all_messages()["Status"]
    back = codec.decode(codec.encode(st, 9)).message
    assert back == st and type(back.law) is ControlLaw and type(back.stats) is m.LoopStats


def test_sample_flags_decode_as_flags():
    back = codec.decode(codec.encode(samples.telemetry(2))).message
    assert all(type(s.flags) is SampleFlags for s in back.samples)
    assert HEADER.size == 8
