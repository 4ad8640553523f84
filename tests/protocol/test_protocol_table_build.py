"""The field and codec tables, built again while a test runs.

``payloads.CODECS`` and every message's rows are built once at import, so a test of the
codec alone never sees a fault in the code that builds them (``fields.real``, ``integer``,
``wire``, ``table``, ``tail``, ``wire_fields``, ``Record.of``, ``payloads._codec``). Here each
codec is built again through those functions and held to the golden vectors, and a probe
message declared with the row helpers is held to the rows written out by hand."""
import dataclasses
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import pytest

from arcdrive.protocol import fields as F
from arcdrive.protocol import messages as m
from arcdrive.protocol import payloads
from arcdrive.protocol.checks import ENCODING
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.header import HEADER, SCHEMA_VERSION
from arcdrive.protocol.shapes import Array

VECTORS = Path(__file__).resolve().parents[1] / "vectors"
sys.path.insert(0, str(VECTORS))
from vector_json import from_fields  # noqa: E402

VALID = json.loads((VECTORS / "zenoh_messages.json").read_text())["vectors"]
REFUSALS = json.loads((VECTORS / "zenoh_refusals.json").read_text())["vectors"]
BY_NAME = {c.cls.__name__: t for t, c in payloads.CODECS.items()}


def rebuilt(type_id):
    """The codec of ``type_id`` built now, from the same class and checks as at import."""
    old = payloads.CODECS[type_id]
    item_check = old.item_record.check if isinstance(old, Array) else None
    new = payloads._codec(old.cls, old.record.check, item_check,
                          type(old) if isinstance(old, Array) else Array)
    assert type(new) is type(old) and new.cls is old.cls
    return new


@pytest.mark.parametrize("v", VALID, ids=[v["name"] for v in VALID])
def test_a_codec_built_now_writes_and_reads_the_golden_bytes(v):
    payload = bytes.fromhex(v["hex"])[HEADER.size:]
    msg = from_fields(v["type"], v["fields"])
    codec = rebuilt(BY_NAME[v["type"]])
    assert codec.encode(msg, ENCODING) == payload
    assert codec.decode(payload) == msg


def _payload_refusals():
    """The refusals whose header is sound: what they test is the payload codec's."""
    out = []
    for v in REFUSALS:
        data = bytes.fromhex(v["hex"])
        if len(data) >= HEADER.size:
            type_id, version, length, _ = HEADER.unpack_from(data)
            if version == SCHEMA_VERSION and type_id in payloads.CODECS \
                    and length == len(data) - HEADER.size:
                out.append(v)
    return out


PAYLOAD_REFUSALS = _payload_refusals()


@pytest.mark.parametrize("v", PAYLOAD_REFUSALS, ids=[v["name"] for v in PAYLOAD_REFUSALS])
def test_a_codec_built_now_refuses_what_the_golden_refusals_hold(v):
    data = bytes.fromhex(v["hex"])
    with pytest.raises(DecodeError) as info:
        rebuilt(data[0]).decode(data[HEADER.size:])
    assert (type(info.value).__name__, str(info.value)) == (v["error"], v["text"])


def test_every_refusal_but_the_header_ones_reaches_a_payload_codec():
    assert len(REFUSALS) - len(PAYLOAD_REFUSALS) == 5  # 7 bytes, version, type, ±1 byte


def _probe():
    """Declared inside a test so that the row helpers run while it does."""
    @dataclass(frozen=True, slots=True)
    class Probe:
        x_m: float = F.real("m", -1.0, 2.0, "position", lo_open=True, note="n1")
        y_s: float = F.real("s", 0.0, 5.0, "time")
        n: int = F.integer("H", "count", unit="count", lo=1, note="n2")
        k: int = F.integer("i", "signed", hi=7, default=3)
        q: int = F.integer("B", "byte", default=0)
        z_v: float = F.real("V", -1.0, 1.0, "volts", default=0.25)
        origin: m.Origin = F.wire(F.Sub(m.Origin, "who", lead=True), m.IN_PROCESS)
        text: str = F.wire(F.Text(20, "words"), "")
    return Probe


def test_the_row_helpers_make_the_rows_they_are_given():
    Probe = _probe()
    sub, *rows = F.table(Probe)
    assert (type(sub), sub.cls, sub.meaning, sub.lead, sub.name) == (F.Sub, m.Origin, "who", True,
                                                                     "origin")
    assert sub.record.cls is m.Origin and sub.record.check is None
    assert [f.name for f in sub.record.fields] == ["daemon_id", "session_id"]
    assert rows == [
        F.Real("d", "m", -1.0, 2.0, "position", True, "n1", "x_m"),
        F.Real("d", "s", 0.0, 5.0, "time", False, "", "y_s"),
        F.Int("H", "count", 1, 0xFFFF, "count", "n2", "n"),
        F.Int("i", "", -0x8000_0000, 7, "signed", "", "k"),
        F.Int("B", "", 0, 0xFF, "byte", "", "q"),
        F.Real("d", "V", -1.0, 1.0, "volts", False, "", "z_v"),
        F.Text(20, "words", "text", "B"),
    ]
    assert F.tail(Probe) == F.Text(20, "words", "text", "B")
    assert [r.name for r in F.wire_fields(Probe)] == ["origin", "x_m", "y_s", "n", "k", "q", "z_v"]
    assert [r.name for r in F.wire_fields(Probe, ("origin", "k"))] == ["x_m", "y_s", "n", "q", "z_v"]


def test_the_row_helpers_keep_the_defaults_they_are_given():
    Probe = _probe()
    defaults = {f.name: f.default for f in dataclasses.fields(Probe)}
    assert defaults == {"x_m": dataclasses.MISSING, "y_s": dataclasses.MISSING,
                        "n": dataclasses.MISSING, "k": 3, "q": 0, "z_v": 0.25, "origin": m.IN_PROCESS,
                        "text": ""}
    p = Probe(0.5, 1.0, 2)
    assert (p.k, p.q, p.z_v, p.origin, p.text) == (3, 0, 0.25, m.IN_PROCESS, "")
    with pytest.raises(TypeError):
        Probe()  # the required rows stay required


def test_a_record_of_a_probe_puts_and_takes_its_values_in_wire_order():
    Probe = _probe()
    record = F.Record.of(Probe, omit=("text",))
    out: list = []
    p = Probe(0.5, 1.0, 2, k=-4, origin=m.Origin(7, 9))
    record.put(p, ENCODING, out)
    assert out == [7, 9, 0.5, 1.0, 2, -4, 0, 0.25]
    assert F.Record.of(m.Move, omit=("origin",)).take(iter([0.1, 1.0, 2.0, 0.5]), ENCODING) \
        == m.Move(0.1, 1.0, 2.0, 0.5)


def test_wire_order_and_lead_rows_set_the_order():
    @dataclass(frozen=True, slots=True)
    class Ordered:
        WIRE_ORDER: ClassVar = ("b", "a")
        a: int = F.integer("B", "first declared")
        b: int = F.integer("H", "first on the wire")

    assert [r.name for r in F.table(Ordered)] == ["b", "a"]
    assert [r.name for r in F.table(m.DriveCommand)] == ["controlword", "u_v", "seq"]
    assert [r.name for r in F.table(m.Move)] == ["origin", "target_m", "v_max_m_s", "a_max_m_s2",
                                                 "dwell_s"]
    assert [r.name for r in F.table(m.Status)][-2:] == ["stats", "daemon_id"]  # no lead: in place


def test_a_field_without_a_row_and_a_tail_not_last_are_refused():
    @dataclass(frozen=True)
    class Plain:
        a: int = F.integer("B", "a row")
        plain: int = 0

    with pytest.raises(TypeError) as info:
        F.table(Plain)
    assert str(info.value) == "field plain declares no wire row"

    @dataclass(frozen=True)
    class TextFirst:
        text: str = F.wire(F.Text(10, "words"))
        a: int = F.integer("B", "a row")

    with pytest.raises(AssertionError, match="the tail goes last"):
        F.tail(TextFirst)
    assert F.tail(m.Move) is None
    assert F.tail(m.Telemetry).cls is m.TelemetrySample
