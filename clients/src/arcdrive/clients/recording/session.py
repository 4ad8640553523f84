"""One recording run: telemetry and estimates from a DriveClient into a RecordWriter.

The zenoh callbacks only enqueue; this class writes from the caller's thread, so the files
have one writer and a batch is on disk (one write(2)) before the next one is looked at.
"""
from __future__ import annotations

import queue
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.messages import Estimates, Telemetry
from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.recording.gaps import Discontinuity, Gap, SeqTracker
from arcdrive.clients.recording.writer import RecordWriter

IDLE_TIMEOUT_S = 5.0
SETTLE_S = 0.5  # after the last sample: wait at most this long for its estimates


@dataclass(frozen=True, slots=True)
class Restart:
    """Where the loop time went back: a new daemon run from data row ``row`` (1-based) on."""

    row: int
    t_before_s: float   # the last loop time of the run before
    t_after_s: float    # the first loop time of the new run


@dataclass
class Summary:
    samples: int = 0
    batches: int = 0
    estimates: int = 0
    estimates_skipped: int = 0
    gaps: list[Gap] = field(default_factory=list)
    missing_cycles: list[int] = field(default_factory=list)  # per gap, from the cycle counter
    discontinuities: list[Discontinuity] = field(default_factory=list)
    estimate_gaps: list[Gap] = field(default_factory=list)
    rejected_payloads: int = 0
    restarts: list[Restart] = field(default_factory=list)  # loop time went back (daemon runs)
    stale_rows: int = 0        # rows flagged FEEDBACK_STALE: no position measured at the row
    no_position_rows: int = 0  # of them, before the drive's first answer (NO_POSITION)
    t_first_s: float | None = None
    t_last_s: float | None = None
    wall_s: float = 0.0
    ended_by: str = ""  # "samples", "duration", "idle", "interrupt"

    @property
    def runs(self) -> list[tuple[float, float]]:
        """(first, last) loop time of each daemon run the recording holds, in order."""
        if self.t_first_s is None or self.t_last_s is None:
            return []
        starts = [self.t_first_s] + [r.t_after_s for r in self.restarts]
        ends = [r.t_before_s for r in self.restarts] + [self.t_last_s]
        return list(zip(starts, ends))

    @property
    def loop_duration_s(self) -> float:
        """Loop time recorded: each run's span, summed (the loop time restarts with a daemon)."""
        return sum(last - first for first, last in self.runs)

    @property
    def missing_batches(self) -> int:
        return sum(g.count for g in self.gaps)


class Recorder:
    """``run()`` records until ``samples`` samples, ``duration_s`` of wall time, or an idle
    stretch of ``idle_timeout_s``; ``stop()`` (from a signal handler) ends it early."""

    def __init__(self, drive: DriveClient, writer: RecordWriter, *, samples: int | None = None,
                 duration_s: float | None = None, idle_timeout_s: float = IDLE_TIMEOUT_S,
                 on_gap: Callable[[str], None] = lambda text: None,
                 on_batch: Callable[[int, int], None] = lambda seq, total: None) -> None:
        self.drive, self.writer = drive, writer
        self.samples_max, self.duration_s, self.idle_timeout_s = samples, duration_s, idle_timeout_s
        self.on_gap, self.on_batch = on_gap, on_batch
        self.summary = Summary()
        self._queue: queue.Queue = queue.Queue()
        self._stopped = False
        self._tel_seq, self._est_seq = SeqTracker(), SeqTracker()
        self._last_cycle: int | None = None

    def stop(self) -> None:
        """End the recording: what was received before the call is still written (the queue
        is drained up to this stop), what arrives after it is not."""
        self._stopped = True
        self._queue.put(("stop", 0, None))

    def run(self) -> Summary:
        s = self.summary
        start = time.monotonic()
        deadline = start + self.duration_s if self.duration_s is not None else None
        with self.drive.subscribe_telemetry(lambda q, m: self._queue.put(("tel", q, m))) as tel, \
                self.drive.subscribe_estimates(lambda q, m: self._queue.put(("est", q, m))) as est:
            try:
                s.ended_by = self._loop(deadline)
                if s.ended_by in ("samples", "duration"):
                    self._settle_estimates()
            finally:
                s.wall_s = time.monotonic() - start
                s.rejected_payloads = tel.rejected + est.rejected
        return s

    def _loop(self, deadline: float | None) -> str:
        idle_until = time.monotonic() + self.idle_timeout_s
        while True:
            now = time.monotonic()
            if deadline is not None and now >= deadline and not self._stopped:
                return "duration"
            wait = idle_until - now if deadline is None else min(idle_until, deadline) - now
            try:
                kind, seq, msg = self._queue.get(timeout=max(wait, 0.0))
            except queue.Empty:
                if time.monotonic() >= idle_until:
                    return "idle"
                continue
            if kind == "stop":
                return "interrupt"
            if kind == "tel":
                idle_until = time.monotonic() + self.idle_timeout_s
                if self._telemetry(seq, msg):
                    return "samples"
            elif kind == "est":
                self._estimates(seq, msg)

    def _settle_estimates(self) -> None:
        """Zenoh orders each key, not the two together: estimates of the recorded span may
        still be in flight. Take those with t_s up to the last sample's, until one at or past
        it arrives (or ``SETTLE_S`` passes), so the estimates cover the telemetry's whole span."""
        t_last = self.summary.t_last_s
        if t_last is None:
            return
        deadline = time.monotonic() + SETTLE_S
        while not self._stopped and (remaining := deadline - time.monotonic()) > 0:
            try:
                kind, seq, msg = self._queue.get(timeout=remaining)
            except queue.Empty:
                return
            if kind == "est":
                if msg.t_s <= t_last:
                    self._estimates(seq, msg)
                if msg.t_s >= t_last:
                    return

    def _telemetry(self, seq: int, tel: Telemetry) -> bool:
        s = self.summary
        jump = self._tel_seq.feed(seq)
        first = tel.samples[0]
        if isinstance(jump, Gap):
            s.gaps.append(jump)
            missing = (first.cycle - self._last_cycle - 1) % (1 << 32) if self._last_cycle is not None else 0
            s.missing_cycles.append(missing)
            self.on_gap(f"gap: telemetry {jump}, {missing} samples (cycles "
                        f"{(self._last_cycle or 0) + 1}..{first.cycle - 1}, loop time "
                        f"{s.t_last_s:.4f}..{first.t_s:.4f} s)")
        elif isinstance(jump, Discontinuity):
            s.discontinuities.append(jump)
            self.on_gap(f"discontinuity: telemetry {jump}")
        limit = None if self.samples_max is None else self.samples_max - s.samples
        n = self.writer.write_telemetry(seq, tel, limit)
        for sample in tel.samples[:n]:
            s.stale_rows += bool(sample.flags & SampleFlags.FEEDBACK_STALE)
            s.no_position_rows += bool(sample.flags & SampleFlags.NO_POSITION)
        s.samples += n
        s.batches += 1
        last = tel.samples[n - 1] if n else first
        self._last_cycle = last.cycle
        if s.t_first_s is None:
            s.t_first_s = first.t_s
        elif n and first.t_s <= s.t_last_s:
            s.restarts.append(Restart(s.samples - n + 1, s.t_last_s, first.t_s))
            self.on_gap(f"restart: the loop time went back from {s.t_last_s:.4f} s to "
                        f"{first.t_s:.4f} s at row {s.samples - n + 1} (a new daemon run); "
                        "`arcdrive analyze FILE --segment K` analyzes one run")
        s.t_last_s = last.t_s
        self.on_batch(seq, s.samples)
        return self.samples_max is not None and s.samples >= self.samples_max

    def _estimates(self, seq: int, est: Estimates) -> None:
        s = self.summary
        jump = self._est_seq.feed(seq)
        if isinstance(jump, Gap):
            s.estimate_gaps.append(jump)
            self.on_gap(f"gap: estimates {jump}")
        if self.writer.write_estimates(seq, est):
            s.estimates += 1
        else:
            s.estimates_skipped += 1
