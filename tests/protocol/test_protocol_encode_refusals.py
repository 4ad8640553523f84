"""The encoder refuses what the decoder refuses, with the same whole text (EncodeError), and
the codec's own guards: the header check, what is not a message, and the wrapping of a
foreign exception raised inside a codec, so none leaks to a caller."""
import math
import struct
from dataclasses import replace

import pytest

from arcdrive.protocol import codec, samples
from arcdrive.protocol import messages as m
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.enums import DriveState, EventKind, Fault, MessageType, Reason
from arcdrive.protocol.errors import DecodeError, EncodeError, WrongLength
from arcdrive.protocol.header import Header
from arcdrive.protocol.payloads import CODECS

HORIZON = samples.all_messages()["DriveHorizon"]
HORIZON_FB = samples.all_messages()["DriveHorizonFeedback"]
MESSAGES = ("Sinusoid, Move, MoveSequence, Hold, Stop, Enable, Disable, SelectLaw, "
            "ResetEstimates, ClearFault, EmergencyStop, LawExtensions, Telemetry, Estimates, "
            "Status, Heartbeat, DriveCommand, DriveFeedback, DriveHorizon, DriveHorizonFeedback, "
            "Event, Query, ConfigReply, ErrorReply")
FAULT_EVENT = " event needs faults ≠ NONE, reason OK, command None and command_seq 0"
COLUMNS = "extension columns (kind, term, parameter) must be unique; repeated: "


def sample(t_s, u_v=0.1):
    return m.TelemetrySample(0, t_s, 0.01, 0.010002, 2e-6, u_v, 1e-4)


def theta(name="M", value=0.5, lo=-1.0, hi=2.0):
    return m.ThetaEntry(name, "V*s^2/m", value, lo, hi)


def spec(kind=EffectKind.POSITION_PERIODIC, term=Term.SIN, parameter=0.0133, theta0=0.0):
    return m.BasisSpec(kind, term, parameter, theta0, -0.1, 0.1, 500.0)


SPRING = dict(kind=EffectKind.POSITION_SPRING, term=Term.POSITION)


@pytest.mark.parametrize("msg, text", [
    # one per field kind: Real (closed, open bound), Int, Micro, Enum, Flags, Ascii, a nested record
    (m.Move(10.5, 0.1, 1.0), "target_m = 10.5 is outside [-10.0, 10.0]"),
    (m.Move(0.0, 0.0, 1.0), "v_max_m_s = 0.0 is outside (0.0, 100.0]"),
    (m.Sinusoid(0.01, 0.0, 0.0, 1.0), "omega_rad_s = 0.0 is outside (0.0, 7853.981633974483]"),
    (m.DriveCommand(70000, 0x0F, 0.0), "seq = 70000 is outside [0, 65535]"),
    (m.DriveFeedback(1, 0x0237, -10_000_001),
     "position_counts = -10000001 is outside [-10000000, 10000000]"),
    (m.DriveCommand(1, 0x0F, 100.5), "u_v = 100.5 is outside [-100.0, 100.0]"),
    (replace(HORIZON, elements=(m.HorizonElement(0.0, 0.0, math.nan, 1.0),)),
     "u_a_v is nan; a finite float in [-100.0, 100.0] is required"),
    (replace(HORIZON, gains=replace(HORIZON.gains, stroke_min_m=0.2)),
     "DriveHorizon gains: stroke_min_m 0.2 must be below stroke_max_m 0.19"),
    (replace(HORIZON_FB, samples=HORIZON_FB.samples[::-1]),
     "DriveHorizonFeedback samples[1].sync = 1233 does not follow samples[0].sync = 1234"),
    (replace(HORIZON_FB, sync=1233), "DriveHorizonFeedback carries a sample of SYNC 1234, "
     "after the SYNC 1233 it answers"),
    (m.SelectLaw(7), "law = 7 is not a ControlLaw; accepted: 1 (DCARC1), 2 (DCARC2), 3 (PID)"),
    (m.SelectLaw(None), "law = None is not a ControlLaw; accepted: 1 (DCARC1), 2 (DCARC2), 3 (PID)"),
    (m.Heartbeat(1.0, DriveState.FAULT, 1 << 13),
     "faults = 8192 has bits outside the defined Fault mask 0x1FFF"),
    (m.Estimates(1.0, (theta(name="1abc"),)),
     "name = '1abc' must match [A-Za-z_][A-Za-z0-9_]* in at most 16 ASCII bytes"),
    (m.Move(0.0, 0.1, 1.0, origin=m.Origin(daemon_id=-1)),
     "daemon_id = -1 is outside [0, 18446744073709551615]"),
    (m.Move(0.0, 0.1, 1.0, origin=5), "expected a Origin, got int"),
    (m.Status(1.0, DriveState.FAULT, Fault.NONE, 1, m.LoopStats(2.0, 0.0, 0, 0, 0)),
     "period_s = 2.0 is outside [0.0, 1.0]"),
    # the cross-field checks of payloads.py
    (m.Sinusoid(6.0, 1.0, -5.0, 1.0),
     "|offset_m| + amplitude_m = 11.0 exceeds the position range 10.0 m"),
    (m.Telemetry((sample(0.0), sample(0.002), sample(0.001))),
     "Telemetry samples[2].t_s = 0.001 does not follow samples[1].t_s = 0.002; t_s must increase"),
    (m.Estimates(1.0, (theta(value=3.0),)), "θ̂ M = 3.0 lies outside its own bounds [-1.0, 2.0]"),
    (m.Estimates(1.0, (theta(lo=5.0),)), "θ M: min 5.0 > max 2.0; min ≤ max is required"),
    (m.Estimates(1.0, (theta(), theta(), theta("B"))), "θ names must be unique; repeated: M"),
    (m.Estimates(1.0, (theta(), theta("B"), theta(), theta("B"))),
     "θ names must be unique; repeated: B, M"),
    (m.ConfigReply((m.ConfigEntry("a", 1.0, ""), m.ConfigEntry("a", 2.0, ""))),
     "config keys must be unique; repeated: a"),
    (m.DriveFeedback(1, 0x0001, 0),
     "statusword 0x0001: bits 0-3, 5, 6 form no CiA 402 state; accepted patterns (mask/value): "
     "NOT_READY 0x4f/0x00, SWITCH_ON_DISABLED 0x4f/0x40, READY_TO_SWITCH_ON 0x6f/0x21, "
     "SWITCHED_ON 0x6f/0x23, OPERATION_ENABLED 0x6f/0x27, QUICK_STOP_ACTIVE 0x6f/0x07, "
     "FAULT_REACTION_ACTIVE 0x4f/0x0f, FAULT 0x4f/0x08"),
    (m.Event(1.0, EventKind.FAULT_RAISED), "a FAULT_RAISED" + FAULT_EVENT),
    (m.Event(1.0, EventKind.FAULT_CLEARED, faults=Fault.OVERRUN, command_seq=5),
     "a FAULT_CLEARED" + FAULT_EVENT),
    (m.Event(1.0, EventKind.FAULT_RAISED, faults=Fault.OVERRUN, command=MessageType.MOVE),
     "a FAULT_RAISED" + FAULT_EVENT),
    (m.Event(1.0, EventKind.FAULT_RAISED, Reason.BUSY, faults=Fault.OVERRUN),
     "a FAULT_RAISED" + FAULT_EVENT),
    (m.Event(1.0, EventKind.COMMAND_ACCEPTED),
     "a COMMAND_ACCEPTED event needs reason OK and a command type"),
    (m.Event(1.0, EventKind.COMMAND_ACCEPTED, Reason.BUSY, command=MessageType.MOVE),
     "a COMMAND_ACCEPTED event needs reason OK and a command type"),
    (m.Event(1.0, EventKind.COMMAND_REJECTED, command=MessageType.MOVE),
     "a COMMAND_REJECTED event needs a reason other than OK"),
    (m.ErrorReply(Reason.OK), "an ErrorReply needs a reason other than OK"),
    (m.LawExtensions((spec(term=Term.ABS_VELOCITY),)),
     "term ABS_VELOCITY is not a term of position_periodic; accepted: SIN, COS"),
    (m.LawExtensions((spec(kind=EffectKind.PARAMETER_DRIFT),)),
     "term SIN is not a term of parameter_drift; accepted: none (not a law column)"),
    (m.LawExtensions((spec(**SPRING, parameter=2.0),)),
     "position_spring term POSITION takes no parameter; parameter = 2.0, 0 is accepted"),
    (m.LawExtensions((spec(kind=EffectKind.TIME_PERIODIC, term=Term.COS, parameter=0.0),)),
     "time_periodic term COS needs parameter > 0 (frequency_hz); got 0.0"),
    (m.LawExtensions((spec(theta0=-0.2),)),
     "position_periodic SIN: theta0 -0.2 lies outside [-0.1, 0.1]"),
    (m.LawExtensions((spec(), spec(term=Term.COS), spec(theta0=0.05), spec(term=Term.COS))),
     COLUMNS + "position_periodic.COS(0.0133), position_periodic.SIN(0.0133)"),
    (m.LawExtensions((spec(**SPRING, parameter=-0.0), spec(**SPRING, parameter=0.0))),
     COLUMNS + "position_spring.POSITION(0.0)"),
])
def test_encode_refuses_with_the_whole_text(msg, text):
    with pytest.raises(EncodeError) as info:
        codec.encode(msg)
    assert str(info.value) == text


def test_what_is_not_a_message_and_a_bad_seq():
    with pytest.raises(EncodeError) as info:
        codec.encode(3.5)  # type: ignore[arg-type]
    assert str(info.value) == f"float is not an arcdrive message; accepted: {MESSAGES}"
    for seq in (-1, 2**32, True, 1.0):
        with pytest.raises(EncodeError) as info:
            codec.encode(m.Hold(), seq)
        assert str(info.value) == f"seq = {seq!r}; an int in [0, 4294967295] is required"


def test_the_edges_of_the_ranges_are_accepted():
    """The values the refusals above sit next to are on the wire and back unchanged."""
    for msg in (m.Move(-10.0, 100.0, 1e4, 1e9), m.DriveCommand(65535, 0xFFFF, -100.0),
                m.DriveFeedback(0, 0x0237, 10_000_000), m.Sinusoid(4.0, 1e-9, -6.0, 1e-9),
                m.Estimates(0.0, (theta(value=-1.0), theta("B", value=2.0))),
                m.Event(0.0, EventKind.FAULT_CLEARED, faults=Fault.DUPLICATE_DRIVE),
                m.LawExtensions((spec(**SPRING, parameter=0.0), spec(theta0=0.1))),
                m.ConfigReply(tuple(m.ConfigEntry(k, 1.0, "") for k in ("a", "b", "c")))):
        assert codec.decode(codec.encode(msg, 4)) == (4, msg)


def test_optional_enums_travel_as_zero():
    data = codec.encode(m.ErrorReply(Reason.MALFORMED), 1)
    assert data[8:14] == bytes([int(Reason.MALFORMED), 0, 0, 0, 0, 0])  # request None, seq 0
    assert codec.decode(data).message.request is None


def test_telemetry_off_the_fast_path_gives_the_same_bytes():
    """Integer times leave the column fast path; the generic path checks order the same way."""
    floats = m.Telemetry((sample(0.0), sample(1.0), sample(2.0)))
    ints = m.Telemetry((sample(0), sample(1), sample(2)))
    assert codec.encode(ints, 3) == codec.encode(floats, 3)
    assert codec.decode(codec.encode(ints, 3)).message == floats


def test_decode_header_alone():
    hold = codec.encode(m.Hold(), 9)
    assert codec.decode_header(hold) == Header(0x13, 4, 16, 9)
    assert codec.decode_header(hold[:8] + bytes(16)) == Header(0x13, 4, 16, 9)
    assert codec.decode_header(struct.pack("<BBHI", 0x13, 4, 0, 1)) == Header(0x13, 4, 0, 1)
    with pytest.raises(WrongLength) as info:
        codec.decode_header("13020000")  # type: ignore[arg-type]
    assert str(info.value) == "expected bytes, got str"
    with pytest.raises(WrongLength) as info:
        codec.decode_header(memoryview(hold)[:7])
    assert str(info.value) == "7 bytes is shorter than the 8-byte header"


def test_a_foreign_exception_in_a_codec_leaves_as_our_error(monkeypatch):
    """Both guards are for bugs, not bad input: no codec raises them today, so a broken one is
    put in its place, and what a caller sees is still an arcdrive error naming the message."""
    hold = CODECS[MessageType.HOLD]
    data = codec.encode(m.Hold(), 1)

    def broken(*_):
        raise KeyError("origin")
    monkeypatch.setattr(hold, "decode", broken)
    with pytest.raises(DecodeError) as info:
        codec.decode(data)
    assert str(info.value) == "internal decoder error on HOLD: KeyError: 'origin'"
    assert type(info.value.__cause__) is KeyError
    for exc in (struct.error("pack expected 2 items for packing (got 1)"), TypeError("x"),
                AttributeError("y"), OverflowError("z")):
        def raising(*_, exc=exc):
            raise exc
        monkeypatch.setattr(hold, "encode", raising)
        with pytest.raises(EncodeError) as info:
            codec.encode(m.Hold())
        assert str(info.value) == f"Hold cannot be encoded: {exc}"
        assert info.value.__cause__ is exc


def test_a_payload_beyond_its_length_field_is_refused(monkeypatch):
    """No message reaches 0xFFFF bytes with today's limits; with the bound lowered to just
    under a Move's 48 bytes the guard refuses it, and at 48 it lets it through."""
    move = m.Move(0.0, 0.1, 1.0)
    monkeypatch.setattr(codec, "_PAYLOAD_MAX", 47)
    with pytest.raises(EncodeError) as info:
        codec.encode(move)
    assert str(info.value) == "payload of 48 bytes exceeds 47"
    monkeypatch.setattr(codec, "_PAYLOAD_MAX", 48)
    assert len(codec.encode(move)) == 8 + 48


def test_non_finite_on_the_encode_side_names_the_open_interval():
    with pytest.raises(EncodeError) as info:
        codec.encode(m.Move(0.0, 0.1, math.inf))
    assert str(info.value) == "a_max_m_s2 is inf; a finite float in (0.0, 10000.0] is required"


def test_a_horizon_may_acknowledge_samples_beyond_its_own_sync():
    """The drive runs on by itself on its own clock, so its samples can be of SYNCs past the
    master's: an ack beyond sync + 1 is what the master holds, and encodes (it once stopped
    the daemon with an EncodeError)."""
    ahead = replace(HORIZON, ack=HORIZON.sync + 32)
    assert codec.decode(codec.encode(ahead, 7)).message == ahead
