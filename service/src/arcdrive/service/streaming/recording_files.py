"""Where the daemon's own recordings go, and how they are read back: the names, the formats
(columns derived from ``TelemetrySample``'s fields) and the retention. Sans-IO but for the
file system.

``record_path = "/var/lib/arcdrive/x.arrow"`` names a series, not one file: every daemon start
writes ``x-<UTC start, µs>-<segment>.arrow`` beside it (``.csv`` for CSV), a new segment when
the current one reaches ``record_rotate_mb``, and the oldest are deleted beyond
``record_keep`` files (least recently written first, never the file being written), so a
restart never overwrites the last run and the disk use is bounded.

Formats: CSV (a header, one row per sample) and Arrow IPC streams (one record batch per
telemetry batch, each with its CRC32, ``arrow_batches``; ``pyarrow.ipc.open_stream`` reads
them, as do polars and pandas). Each batch is written with one write(2), so a kill -9 leaves
complete rows (CSV) or a stream whose last, partial message ``read_recording`` leaves out.
"""
from __future__ import annotations

import datetime as dt
import logging
from pathlib import Path

from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime.recording import INT_COLUMNS, TELEMETRY_COLUMNS
from arcdrive.service.streaming.arrow_batches import read_batches

log = logging.getLogger("arcdrive.recording")

FORMATS = (".arrow", ".csv")
COLUMNS = TELEMETRY_COLUMNS


def check_format(path: str | Path) -> str:
    suffix = Path(path).suffix
    if suffix not in FORMATS:
        raise ConfigError(f"record_path = {str(path)!r} ends in {suffix or 'nothing'!r}; "
                          f"accepted: {', '.join(FORMATS)} (Arrow IPC stream or CSV)")
    return suffix


def segment_path(base: Path, started: dt.datetime, segment: int) -> Path:
    stamp = started.strftime("%Y%m%dT%H%M%S.%fZ")
    return base.with_name(f"{base.stem}-{stamp}-{segment:04d}{base.suffix}")


def recordings(base: str | Path) -> list[Path]:
    """Every file of the series ``base``, oldest first (the names sort by start and segment)."""
    base = Path(base)
    return sorted(base.parent.glob(f"{base.stem}-*{base.suffix}"))


def _written_order(path: Path) -> tuple[int, str]:
    try:
        return path.stat().st_mtime_ns, path.name
    except FileNotFoundError:
        return 0, path.name


def prune(base: Path, keep: int, current: Path) -> list[Path]:
    """Delete the series' files beyond ``keep``, least recently written first, never
    ``current`` (the file being written; it counts as one of ``keep``); return what was
    deleted. The order is the files' mtime, not their names: a name holds the wall clock at
    a start, and after the clock went back (or beside files named in the future) the file
    being written would sort first."""
    others = sorted((f for f in recordings(base) if f != current), key=_written_order)
    gone = others[:max(len(others) + 1 - keep, 0)]
    for f in gone:
        f.unlink(missing_ok=True)
    return gone


def read_recording(path: str | Path, damaged: list[str] | None = None) -> dict[str, list]:
    """The columns of one recording file as lists. Arrow: a batch that does not decode or
    fails its CRC32 is left out, logged as a warning and told to ``damaged`` (one line each,
    the file named), and the batches after it are read (``arrow_batches``); a partial last
    batch (a kill) likewise. CSV: a partial last line is left out."""
    path = Path(path)
    if path.suffix == ".csv":
        lines = path.read_text().splitlines()
        names = lines[0].split(",")
        rows = [ln.split(",") for ln in lines[1:] if ln.count(",") == len(names) - 1]
        return {n: [int(r[i]) if n in INT_COLUMNS else float(r[i]) for r in rows]
                for i, n in enumerate(names)}
    out: dict[str, list] = {n: [] for n in COLUMNS}
    found: list[str] = []
    for batch in read_batches(path.read_bytes(), found):
        for n in COLUMNS:
            out[n].extend(batch.column(n).to_pylist())
    for line in found:
        log.warning("%s: %s", path, line)
    if damaged is not None:
        damaged.extend(f"{path}: {line}" for line in found)
    return out
