"""The telemetry recording formats, derived from ``TelemetrySample``'s field table.

One row per sample: the batch's ``seq``, then every field of the sample in wire order. The
daemon's own recorder (CSV or Arrow IPC) and ``arcdrive record`` (CSV) both write these, so a
field added to the table appears in every recording with no other change.
"""
from __future__ import annotations

import operator
from collections.abc import Sequence
from typing import Any

from arcdrive.protocol.fields import Flags, Int, Micro, Real, wire_fields
from arcdrive.protocol.messages import TelemetrySample

_ROWS = wire_fields(TelemetrySample)
TELEMETRY_COLUMNS: tuple[str, ...] = ("seq",) + tuple(r.name for r in _ROWS)
INT_COLUMNS: frozenset[str] = frozenset(
    {"seq"} | {r.name for r in _ROWS if isinstance(r, (Int, Flags))})
_ROW = operator.attrgetter(*(r.name for r in _ROWS))
# %d writes an int (and a flag's value), %r a float exactly as repr() does
_CSV_ROW = ",".join(["%d"] + ["%r" if isinstance(r, (Real, Micro)) else "%d" for r in _ROWS]) + "\n"
_ARROW_INT = {"B": "uint8", "H": "uint16", "I": "uint32", "Q": "uint64", "i": "int32"}


def csv_header() -> str:
    return ",".join(TELEMETRY_COLUMNS) + "\n"


def csv_rows(seq: int, samples: Sequence[TelemetrySample]) -> str:
    """The CSV lines of one telemetry batch (its samples, all tagged ``seq``)."""
    row = _CSV_ROW
    return "".join([row % ((seq,) + _ROW(s)) for s in samples])


def arrow_schema(pa: Any) -> Any:
    """The Arrow schema of a recording (``pa`` is the pyarrow module, imported by the caller)."""
    types = [("seq", pa.uint32())]
    for r in _ROWS:
        code = getattr(r, "code", "d")
        types.append((r.name, getattr(pa, _ARROW_INT[code])() if code in _ARROW_INT
                      else pa.float64()))
    return pa.schema(types)


def arrow_columns(seq: int, samples: Sequence[TelemetrySample]) -> list[list]:
    """The columns of one batch, in ``TELEMETRY_COLUMNS`` order, as Arrow takes them."""
    cols = [[seq] * len(samples)] + [list(c) for c in zip(*map(_ROW, samples))]
    for k, r in enumerate(_ROWS, start=1):
        if isinstance(r, Flags):
            cols[k] = [int(f) for f in cols[k]]
    return cols
