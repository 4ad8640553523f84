"""The daemon's own telemetry recording (``record_path``): one row per sample with the batch's
sequence number, in a new file per start, rotated by size and pruned by count
(``recording_files``). Each batch is encoded first and written with one write(2) on an
unbuffered descriptor opened with O_EXCL, so a kill -9 never leaves half a row and two
daemons never share a file.

What a kill -9 loses: the samples not yet written, i.e. the batch the loop is filling (at most
N − 1 = 49 samples at the default ``telemetry_batch`` N = 50, 20 ms) plus any batch still in the
publisher's queue (normally none). Tested in ``tests/faults/test_kill9.py``: ≤ one batch of N.

Gaps: sequence numbers are given by the publisher after the outbox, so a batch the full outbox
dropped leaves no seq gap; the recorder therefore checks the cycle counter instead. A jump in
``cycle`` after a sample flagged OVERRUN is deadlines the loop skipped (nothing was computed,
nothing is lost); any other jump is lost data, counted in ``gap_count``/``gap_samples`` and
logged as a warning naming the cycles. The loop flags the sample of the cycle that overran
before that sample's batch leaves, also when it is the batch's last, so every skip is flagged.
"""
from __future__ import annotations

import datetime as dt
import logging
import os
from pathlib import Path

from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime import recording
from arcdrive.service.streaming import recording_files as rf
from arcdrive.service.streaming.outbox import Item

log = logging.getLogger("arcdrive.recorder")


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:  # a regular file takes it in one call; the loop only guards short writes
        view = view[os.write(fd, view):]


class _Csv:
    def header(self) -> bytes:
        return recording.csv_header().encode()

    def batch(self, seq: int, samples) -> bytes:
        return recording.csv_rows(seq, samples).encode()


class _Arrow:
    def __init__(self) -> None:
        import pyarrow as pa
        self.pa = pa
        self.schema = recording.arrow_schema(pa)

    def header(self) -> bytes:
        return self.schema.serialize().to_pybytes()

    def batch(self, seq: int, samples) -> bytes:
        cols = recording.arrow_columns(seq, samples)
        return self.pa.record_batch(cols, schema=self.schema).serialize().to_pybytes()


class Recorder:
    def __init__(self, axis: str, path: str | Path, *,
                 rotate_bytes: int = 256 << 20, keep: int = 20) -> None:
        self.axis, self.base = axis, Path(path)
        self.rotate_bytes, self.keep = rotate_bytes, keep
        self._format = _Arrow() if rf.check_format(self.base) == ".arrow" else _Csv()
        self.base.parent.mkdir(parents=True, exist_ok=True)
        self._started = dt.datetime.now(dt.timezone.utc)
        self._segment = 0
        self._fd = -1
        self.files: list[Path] = []
        self._open()
        self.rows = 0
        self.gap_count = self.gap_samples = 0
        self._last_cycle: int | None = None
        self._last_overrun = False

    @property
    def path(self) -> Path:
        """The file being written now."""
        return self.files[-1]

    def _open(self) -> None:
        path = rf.segment_path(self.base, self._started, self._segment)
        try:
            self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            raise ConfigError(f"recording {path} exists already: another daemon writes this "
                              f"axis' series {self.base}; give each daemon its own record_path") from None
        _write_all(self._fd, self._format.header())
        self._size = 0
        self.files.append(path)
        rf.prune(self.base, self.keep)

    def deliver(self, item: Item, payload: bytes, seq: int) -> None:
        if item.kind != "telemetry" or item.axis != self.axis or self._fd < 0:
            return
        samples = item.message.samples
        self._check_gap(samples[0].cycle, samples[0].t_s)
        data = self._format.batch(seq, samples)
        _write_all(self._fd, data)
        self._size += len(data)
        self.rows += len(samples)
        for prev, s in zip(samples, samples[1:]):       # inside a batch: skipped deadlines only
            if s.cycle != (prev.cycle + 1) & 0xFFFF_FFFF and not prev.flags & SampleFlags.OVERRUN:
                self._gap(prev.cycle, s.cycle, s.t_s)
        self._last_cycle, self._last_overrun = samples[-1].cycle, bool(
            samples[-1].flags & SampleFlags.OVERRUN)
        if self._size >= self.rotate_bytes:
            os.close(self._fd)
            self._segment += 1
            self._open()

    def _check_gap(self, cycle: int, t_s: float) -> None:
        if self._last_cycle is None or self._last_overrun:
            return
        if (cycle - self._last_cycle - 1) & 0xFFFF_FFFF:
            self._gap(self._last_cycle, cycle, t_s)

    def _gap(self, last: int, cycle: int, t_s: float) -> None:
        missing = (cycle - last - 1) & 0xFFFF_FFFF
        self.gap_count += 1
        self.gap_samples += missing
        log.warning("recording gap", extra={"axis": self.axis, "cycles": [last + 1, cycle - 1],
                                            "samples": missing, "t_s": t_s,
                                            "path": str(self.path)})

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1
