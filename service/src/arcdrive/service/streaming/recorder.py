"""The daemon's own telemetry recording (``record_path``): a CSV with one row per sample and the
batch's sequence number, each batch formatted first and written with one write(2) on an
unbuffered descriptor, so a kill -9 never leaves half a line and every line on disk is a
complete sample.

What a kill -9 loses: the samples not yet written, i.e. the batch the loop is filling (at most
N − 1 = 49 samples at the default ``telemetry_batch`` N = 50, 20 ms) plus any batch still in the
publisher's queue (normally none: the publisher writes a batch within ~1 ms of the loop handing
it over). Tested in ``tests/faults/test_kill9.py``: ≤ one batch of N.

Gaps: sequence numbers are given by the publisher after the outbox, so a batch the full outbox
dropped leaves no seq gap; the recorder therefore checks the cycle counter instead. A jump in
``cycle`` after a sample flagged OVERRUN is deadlines the loop skipped (nothing was computed,
nothing is lost); any other jump is lost data, counted in ``gap_count``/``gap_samples`` and
logged as a warning naming the cycles. One exception: the loop flags an overrun on the sample
still in its batch, so an overrun in the cycle that completed a batch loses its flag; a jump of
fewer than N cycles at a batch boundary is therefore counted as ``unflagged_skips`` (a lost
batch is always N samples, so this never hides lost data).
"""
from __future__ import annotations

import logging
import os
from pathlib import Path

from arcdrive.protocol.enums import SampleFlags
from arcdrive.service.streaming.outbox import Item

HEADER = "seq,cycle,t_s,y_d_m,y_m,e_m,u_v,p_m_s,flags\n"
log = logging.getLogger("arcdrive.recorder")


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:  # a regular file takes it in one call; the loop only guards short writes
        view = view[os.write(fd, view):]


class Recorder:
    def __init__(self, axis: str, path: str | Path, batch: int = 50) -> None:
        self.axis, self.path, self.batch = axis, Path(path), batch
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        _write_all(self._fd, HEADER.encode())
        self.rows = 0
        self.gap_count = self.gap_samples = self.unflagged_skips = 0
        self._last_cycle: int | None = None
        self._last_overrun = False

    def deliver(self, item: Item, payload: bytes, seq: int) -> None:
        if item.kind != "telemetry" or item.axis != self.axis or self._fd < 0:
            return
        samples = item.message.samples
        self._check_gap(samples[0].cycle, samples[0].t_s)
        _write_all(self._fd, "".join(
            f"{seq},{s.cycle},{s.t_s!r},{s.y_d_m!r},{s.y_m!r},{s.e_m!r},{s.u_v!r},{s.p_m_s!r},"
            f"{int(s.flags)}\n" for s in samples).encode())
        self.rows += len(samples)
        for prev, s in zip(samples, samples[1:]):       # inside a batch: skipped deadlines only
            if s.cycle != (prev.cycle + 1) & 0xFFFF_FFFF and not prev.flags & SampleFlags.OVERRUN:
                self._gap(prev.cycle, s.cycle, s.t_s)
        self._last_cycle, self._last_overrun = samples[-1].cycle, bool(
            samples[-1].flags & SampleFlags.OVERRUN)

    def _check_gap(self, cycle: int, t_s: float) -> None:
        if self._last_cycle is None or self._last_overrun:
            return
        jump = (cycle - self._last_cycle - 1) & 0xFFFF_FFFF
        if 0 < jump < self.batch:
            self.unflagged_skips += 1
        elif jump:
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
