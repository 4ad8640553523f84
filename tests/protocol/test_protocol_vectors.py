"""The committed golden vectors, both directions: decode(hex) == fields, encode(fields) == hex.
Regenerate only after a deliberate schema change: .venv/bin/python tests/vectors/gen_vectors.py"""
import json
import sys
from pathlib import Path

import pytest

from arcdrive.protocol import codec, errors
from arcdrive.protocol.can import frames
from arcdrive.protocol.header import HEADER, SCHEMA_VERSION

VECTORS = Path(__file__).resolve().parents[1] / "vectors"
sys.path.insert(0, str(VECTORS))
from vector_json import from_fields, to_fields  # noqa: E402


def load(name):
    doc = json.loads((VECTORS / name).read_text())
    assert doc["schema_version"] == SCHEMA_VERSION and doc["header_layout"] == HEADER.format
    assert doc["vectors"], f"{name} holds no vectors"
    return doc["vectors"]


VALID, INVALID, CAN = load("zenoh_messages.json"), load("zenoh_invalid.json"), load("can_frames.json")


@pytest.mark.parametrize("v", VALID, ids=[v["name"] for v in VALID])
def test_decode_matches_fields(v):
    seq, msg = codec.decode(bytes.fromhex(v["hex"]))
    assert seq == v["seq"]
    assert type(msg).__name__ == v["type"]
    assert to_fields(msg) == v["fields"]


@pytest.mark.parametrize("v", VALID, ids=[v["name"] for v in VALID])
def test_encode_matches_hex(v):
    assert codec.encode(from_fields(v["type"], v["fields"]), v["seq"]).hex() == v["hex"]


def test_vectors_cover_every_message_type():
    from arcdrive.protocol.payloads import CODECS
    assert {v["type"] for v in VALID} == {c.cls.__name__ for c in CODECS.values()}


@pytest.mark.parametrize("v", INVALID, ids=[v["name"] for v in INVALID])
def test_invalid_vector_raises_its_error(v):
    with pytest.raises(getattr(errors, v["error"])) as info:
        codec.decode(bytes.fromhex(v["hex"]))
    assert type(info.value).__name__ == v["error"]


@pytest.mark.parametrize("v", CAN, ids=[f'{v["frame"]}-{v["hex"]}' for v in CAN])
def test_can_frame_vectors(v):
    data = bytes.fromhex(v["hex"])
    if v["frame"] == "RPDO1":
        assert v["cob_id"] == frames.rpdo1_id(v["node"])
        assert to_fields(frames.decode_rpdo1(data)) == v["fields"]
        assert frames.encode_rpdo1(from_fields("DriveCommand", v["fields"])) == data
    else:
        assert v["cob_id"] == frames.tpdo1_id(v["node"])
        assert to_fields(frames.decode_tpdo1(data)) == v["fields"]
        assert frames.encode_tpdo1(from_fields("DriveFeedback", v["fields"])) == data
