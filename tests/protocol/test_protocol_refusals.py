"""The decoder refuses each golden invalid payload of tests/vectors/zenoh_refusals.json with
its own error class and the whole hand-written text: the field, the value and what is accepted.
One vector per range and cross-field check, so a check removed or loosened (u_v beyond ±100 V,
an open bound made closed, the wrong sample named) fails here. Regenerate the file only after
a deliberate change: .venv/bin/python tests/vectors/gen_refusals.py"""
import json
from pathlib import Path

import pytest

from arcdrive.protocol import codec, errors
from arcdrive.protocol.header import HEADER, SCHEMA_VERSION

DOC = json.loads((Path(__file__).resolve().parents[1] / "vectors" / "zenoh_refusals.json")
                 .read_text())
REFUSALS = DOC["vectors"]


def test_the_file_is_of_this_schema():
    assert DOC["schema_version"] == SCHEMA_VERSION and DOC["header_layout"] == HEADER.format
    assert len(REFUSALS) >= 50


@pytest.mark.parametrize("v", REFUSALS, ids=[v["name"] for v in REFUSALS])
def test_decode_refuses_with_the_whole_text(v):
    with pytest.raises(errors.DecodeError) as info:
        codec.decode(bytes.fromhex(v["hex"]))
    assert type(info.value).__name__ == v["error"]
    assert str(info.value) == v["text"]
