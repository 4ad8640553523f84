"""One field table per message: the layout, the codec, the spec and the recordings follow it."""
import dataclasses
from pathlib import Path

import pytest

from arcdrive.protocol import codec, layouts, spec
from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol import messages as m
from arcdrive.protocol.fields import Real, table, wire_fields
from arcdrive.protocol.payloads import CODECS
from arcdrive.runtime import recording

README = Path(__file__).parents[2] / "protocol" / "README.md"


def test_the_readme_spec_tables_are_what_the_field_tables_write():
    text = README.read_text(encoding="utf-8")
    assert spec.BLOCK.search(text), "protocol/README.md has no fields blocks"
    assert spec.render(text) == text, (
        "protocol/README.md differs from the field tables: run "
        "`.venv/bin/python -m arcdrive.protocol.spec protocol/README.md`")


def test_every_message_field_has_a_row_with_a_meaning():
    for shape in CODECS.values():
        for row in table(shape.cls):
            assert row.meaning.strip(), (shape.cls.__name__, row.name)


def test_a_telemetry_sample_row_reaches_layout_spec_and_recordings():
    rows = wire_fields(m.TelemetrySample)
    assert layouts.TELEMETRY_SAMPLE.format == "<" + "".join(r.code for r in rows)
    assert recording.TELEMETRY_COLUMNS == ("seq",) + tuple(r.name for r in rows)
    md = spec.markdown(m.TelemetrySample)
    for r in rows:
        assert f"| {r.name} |" in md


def test_csv_rows_round_trip_every_field_exactly():
    sample = m.TelemetrySample(7, 0.1 + 0.2, -1e-6 / 3, 1e-6 / 7, 0.0, -2.5, 3.0,
                               SampleFlags.ENABLED)
    line = recording.csv_rows(42, [sample]).rstrip("\n").split(",")
    assert line[0] == "42"
    for name, text in zip(recording.TELEMETRY_COLUMNS[1:], line[1:]):
        value = getattr(sample, name)
        assert (int(text) if name in recording.INT_COLUMNS else float(text)) == value, name


def test_a_row_out_of_range_is_refused_on_the_fast_path_with_its_name():
    ok = m.TelemetrySample(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    rows = {r.name: r for r in wire_fields(m.TelemetrySample) if isinstance(r, Real)}
    for name, row in rows.items():
        bad = dataclasses.replace(ok, **{name: row.hi * 2 if row.hi else 1.0})
        with pytest.raises(Exception, match=name):
            codec.encode(m.Telemetry((bad,)), 1)
