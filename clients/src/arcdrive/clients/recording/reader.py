"""Read a recording's CSV back as numpy columns."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from arcdrive.protocol.errors import AnalysisError


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Columns by header name, as float64 (int64 for seq, cycle, flags).

    A last line without its newline (a writer killed in the middle of a write, which the
    recorder avoids but another writer might not) is dropped rather than misread.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise AnalysisError(f"cannot read {path}: {err.strerror}") from err
    lines = text.split("\n")
    if not lines or not lines[0]:
        raise AnalysisError(f"{path} has no header line")
    header = lines[0].split(",")
    body = lines[1:-1]  # the last piece is "" (a complete file) or a partial line
    rows = [line.split(",") for line in body if line]
    for k, row in enumerate(rows):
        if len(row) != len(header):
            raise AnalysisError(f"{path} line {k + 2} has {len(row)} fields; the header has "
                                f"{len(header)}")
    table = np.array(rows, dtype=object).reshape(len(rows), len(header))
    out: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        kind = np.int64 if name in ("seq", "cycle", "flags") else np.float64
        out[name] = table[:, j].astype(kind)
    return out
