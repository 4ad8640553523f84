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

Control never waits for the recording. A file that cannot be made or written (a full or
read-only disk) degrades it: one warning, ``degraded`` says why, ``lost_rows`` counts the
samples not written, and a new segment is tried after 1 s, then after twice as long each
time up to 60 s; the next one that opens resumes the series (one info line). Only an axis
with ``record_required = true`` refuses to start instead. A failed start leaves no empty file.
"""
from __future__ import annotations

import datetime as dt
import logging
import os
import time
from collections.abc import Callable
from pathlib import Path

from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime import recording
from arcdrive.service.streaming import recording_files as rf
from arcdrive.service.streaming.arrow_batches import Encoder
from arcdrive.service.streaming.outbox import Item

log = logging.getLogger("arcdrive.recorder")
RETRY_FIRST_S, RETRY_MAX_S = 1.0, 60.0   # back-off of a degraded recording's retries


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:  # a regular file takes it in one call; the loop only guards short writes
        view = view[os.write(fd, view):]


class _Csv:
    def header(self) -> bytes:
        return recording.csv_header().encode()

    def batch(self, seq: int, samples) -> bytes:
        return recording.csv_rows(seq, samples).encode()


class Recorder:
    def __init__(self, axis: str, path: str | Path, *, rotate_bytes: int = 256 << 20,
                 keep: int = 20, required: bool = False,
                 now: Callable[[], float] = time.monotonic) -> None:
        self.axis, self.base = axis, Path(path)
        self.rotate_bytes, self.keep = rotate_bytes, keep
        self._format = Encoder() if rf.check_format(self.base) == ".arrow" else _Csv()
        self._now = now
        self._started = dt.datetime.now(dt.timezone.utc)
        self._segment = 0
        self._fd = -1
        self._closed = False
        self.files: list[Path] = []
        self.rows = self.lost_rows = 0
        self.gap_count = self.gap_samples = 0
        self.degraded: str | None = None      # why nothing is written now; None: recording
        self._retry_at, self._backoff_s = 0.0, RETRY_FIRST_S
        self._last_cycle: int | None = None
        self._last_overrun = False
        try:
            self._open()
        except OSError as err:
            if required:
                raise ConfigError(f"axis {axis}: the recording {self.base} cannot be written "
                                  f"({err.strerror}); record_required = true refuses the start "
                                  "(free the disk, or set record_required = false to run "
                                  "with the recording degraded)") from None
            self._degrade(err)

    @property
    def path(self) -> Path | None:
        """The file being written now (the last one, while degraded; None before any)."""
        return self.files[-1] if self.files else None

    def _open(self) -> None:
        """A new segment with its header, or OSError with no file left behind."""
        path = rf.segment_path(self.base, self._started, self._segment)
        self._segment += 1
        self.base.parent.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            raise ConfigError(f"recording {path} exists already: another daemon writes this "
                              f"axis' series {self.base}; give each daemon its own record_path") from None
        try:
            _write_all(fd, self._format.header())
        except OSError:
            os.close(fd)
            path.unlink(missing_ok=True)      # no empty or header-only file from a failed try
            raise
        self._fd, self._size = fd, 0
        self.files.append(path)
        try:
            rf.prune(self.base, self.keep, path)
        except OSError as err:
            log.warning("recording retention could not delete an old file: %s", err.strerror,
                        extra={"axis": self.axis, "path": str(path)})

    def _degrade(self, err: OSError) -> None:
        if self._fd >= 0:
            try:
                os.close(self._fd)
            except OSError:
                pass
            self._fd = -1
        first = self.degraded is None
        self.degraded = f"{err.filename or self.base}: {err.strerror}"
        self._retry_at = self._now() + self._backoff_s
        if first:
            log.warning("recording degraded: %s; control runs on, the rows not written are "
                        "counted (recorder_lost_rows), a new file is tried in %g s and then "
                        "up to every %g s", self.degraded, self._backoff_s, RETRY_MAX_S,
                        extra={"axis": self.axis, "path": str(self.base)})
        self._backoff_s = min(2 * self._backoff_s, RETRY_MAX_S)

    def _resumed(self) -> bool:
        """While degraded: try a new segment once the back-off allows; True once writing."""
        if self._now() < self._retry_at:
            return False
        try:
            self._open()
        except (OSError, ConfigError) as err:
            self._degrade(err if isinstance(err, OSError) else OSError(0, str(err)))
            return False
        log.info("recording resumed", extra={"axis": self.axis, "path": str(self.path),
                                             "lost_rows": self.lost_rows,
                                             "was": self.degraded})
        self.degraded, self._backoff_s = None, RETRY_FIRST_S
        self._last_cycle = None               # the rows between are lost_rows, not a gap
        return True

    def deliver(self, item: Item, payload: bytes, seq: int) -> None:
        if item.kind != "telemetry" or item.axis != self.axis or self._closed:
            return
        samples = item.message.samples
        if self._fd < 0 and not self._resumed():
            self.lost_rows += len(samples)
            return
        data = self._format.batch(seq, samples)
        try:
            _write_all(self._fd, data)
        except OSError as err:
            self.lost_rows += len(samples)
            self._degrade(err)
            return
        self._check_gap(samples[0].cycle, samples[0].t_s)
        self._size += len(data)
        self.rows += len(samples)
        for prev, s in zip(samples, samples[1:]):       # inside a batch: skipped deadlines only
            if s.cycle != (prev.cycle + 1) & 0xFFFF_FFFF and not prev.flags & SampleFlags.OVERRUN:
                self._gap(prev.cycle, s.cycle, s.t_s)
        self._last_cycle, self._last_overrun = samples[-1].cycle, bool(
            samples[-1].flags & SampleFlags.OVERRUN)
        if self._size >= self.rotate_bytes:
            os.close(self._fd)
            self._fd = -1
            try:
                self._open()
            except OSError as err:
                self._degrade(err)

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
        self._closed = True
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1
