"""DriveHorizonFeedback's column path (``fastpath.RowItemsArray``) against the generic Array
path it stands in for: the same bytes, the same messages, the same refusals."""
import dataclasses
import math

import pytest
from hypothesis import given, settings
from protocol_strategies import drive_horizon_feedback

from arcdrive.protocol import messages as m
from arcdrive.protocol.checks import ENCODING
from arcdrive.protocol.enums import DriveSampleFlags, MessageType
from arcdrive.protocol.errors import DecodeError, EncodeError
from arcdrive.protocol.fastpath import RowItemsArray
from arcdrive.protocol.payloads import CODECS
from arcdrive.protocol.shapes import Array

SHAPE = CODECS[MessageType.DRIVE_HORIZON_FEEDBACK]


def _generic_encode(msg) -> bytes:
    return Array.encode(SHAPE, msg, ENCODING)


def _generic_decode(payload: bytes):
    return Array.decode(SHAPE, payload)


def test_the_answer_goes_the_column_way():
    assert isinstance(SHAPE, RowItemsArray)


@settings(max_examples=300, deadline=None)
@given(drive_horizon_feedback())
def test_both_paths_give_the_same_bytes_and_messages(msg):
    payload = SHAPE.encode(msg, ENCODING)
    assert payload == _generic_encode(msg)
    back = SHAPE.decode(payload)
    assert back == _generic_decode(payload) == msg
    assert [type(s.flags) for s in back.samples] == [DriveSampleFlags] * len(msg.samples)


FB = m.DriveHorizonFeedback(1, 0x0237, 1000, 1007, 240, 990, samples=tuple(
    m.DriveSample(1000 + k, 1000 + k, 1e-3, 0.25, DriveSampleFlags.ENABLED) for k in range(4)))


def _with_sample(k: int, **change) -> m.DriveHorizonFeedback:
    samples = list(FB.samples)
    samples[k] = dataclasses.replace(samples[k], **change)
    return dataclasses.replace(FB, samples=tuple(samples))


@pytest.mark.parametrize("change, says", [
    ({"y_d_m": math.nan}, "y_d_m is nan"),
    ({"y_d_m": 1e9}, "y_d_m = 1000000000.0 is outside"),
    ({"u_v": math.inf}, "u_v is inf"),
    ({"u_v": 1e6}, "u_v = 1000000.0 is outside"),
    ({"flags": 0x80}, "flags = 128 has bits outside"),
    ({"position_counts": 1.5}, "position_counts must be an int"),
    ({"sync": True}, "sync must be an int"),
])
def test_a_bad_sample_is_refused_by_name_as_the_generic_path_refuses_it(change, says):
    bad = _with_sample(2, **change)
    with pytest.raises(EncodeError, match=says):
        SHAPE.encode(bad, ENCODING)
    with pytest.raises(EncodeError, match=says):
        _generic_encode(bad)


def test_a_payload_the_column_path_refuses_is_refused_by_the_generic_one_with_its_name():
    payload = bytearray(SHAPE.encode(FB, ENCODING))
    flags_at = len(payload) - 1                    # the last sample's flags byte
    payload[flags_at] = 0x80
    with pytest.raises(DecodeError, match="flags = 128 has bits outside"):
        SHAPE.decode(bytes(payload))
    unordered = dataclasses.replace(FB, samples=FB.samples[::-1])
    raw = Array.encode(SHAPE, dataclasses.replace(FB, samples=()), ENCODING)   # the head ...
    head = raw[:-1] + bytes([4])                                               # ... for 4
    items = b"".join(SHAPE.item.pack(s.sync, s.position_counts, s.y_d_m, round(s.u_v * 1e6),
                                     int(s.flags)) for s in unordered.samples)
    with pytest.raises(DecodeError, match=r"samples\[1\].sync = 1002 does not follow"):
        SHAPE.decode(head + items)
