"""Absolute deadlines with skip-ahead, and the statistics of how well they were met. Sans-IO:
the caller passes the times it measured.

Deadlines sit on the grid t0 + n T. A cycle that ends after the next deadline is an overrun;
the schedule then skips to the first deadline still in the future, so a pause costs the missed
cycles and never produces a burst of back-to-back catch-up cycles.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from arcdrive.protocol.messages import LoopStats

_BIN_S = 1e-6          # lateness histogram: 1 µs bins ...
_BINS = 20_000         # ... up to 20 ms; later wake-ups land in the last bin


class Schedule:
    def __init__(self, period_s: float, t0_s: float) -> None:
        self.period_s, self.t0_s = period_s, t0_s
        self.n = 0                      # grid index of the next deadline

    @property
    def deadline_s(self) -> float:
        return self.t0_s + self.n * self.period_s

    def finish(self, end_s: float, step: int = 1) -> int:
        """Advance ``step`` periods past a cycle that ended at ``end_s``; return how many
        deadlines were skipped."""
        self.n += step
        late = end_s - self.deadline_s
        if late <= 0:
            return 0
        skipped = math.floor(late / self.period_s) + 1
        self.n += skipped
        return skipped


@dataclass(frozen=True, slots=True)
class TimingReport:
    cycles: int
    rate_hz: float
    period_mean_s: float
    jitter_p50_s: float      # lateness of the cycle start behind its deadline
    jitter_p99_s: float
    jitter_max_s: float
    overruns: int            # cycles that ended after the next deadline
    skipped: int             # deadlines skipped after overruns
    overrun_fraction: float


class TimingStats:
    def __init__(self, period_s: float) -> None:
        self.period_s = period_s
        self.reset()

    def reset(self) -> None:
        """Start counting afresh (a benchmark measuring the steady state only)."""
        self.cycles = self.overruns = self.skipped = self.missed_feedback = 0
        self.first_s: float | None = None
        self.last_s: float | None = None
        self.max_late_s = 0.0
        self.max_period_dev_s = 0.0
        self._hist = np.zeros(_BINS, dtype=np.int64)

    def start(self, now_s: float, deadline_s: float, step: int = 1) -> None:
        """A cycle started at ``now_s`` for ``deadline_s``, ``step`` periods after the one
        before it (the split exchange's cycles are several periods apart)."""
        late = max(now_s - deadline_s, 0.0)
        self._hist[min(int(late / _BIN_S), _BINS - 1)] += 1
        self.max_late_s = max(self.max_late_s, late)
        if self.last_s is not None:
            self.max_period_dev_s = max(self.max_period_dev_s,
                                        abs(now_s - self.last_s - step * self.period_s))
        if self.first_s is None:
            self.first_s = now_s
        self.last_s = now_s
        self.cycles += 1

    def end(self, skipped: int) -> None:
        if skipped:
            self.overruns += 1
            self.skipped += skipped

    def _percentile(self, q: float) -> float:
        total = int(self._hist.sum())
        if total == 0:
            return 0.0
        idx = int(np.searchsorted(np.cumsum(self._hist), math.ceil(q * total)))
        return idx * _BIN_S

    def mean_period_s(self) -> float:
        if self.cycles < 2:
            return self.period_s
        return (self.last_s - self.first_s) / (self.cycles - 1)

    def loop_stats(self) -> LoopStats:
        """The protocol's LoopStats; ``jitter_s`` is the worst deviation of a measured period."""
        return LoopStats(period_s=min(self.mean_period_s(), 1.0),
                         jitter_s=min(self.max_period_dev_s, 1.0),
                         overruns=min(self.overruns, 0xFFFF_FFFF),
                         missed_feedback=min(self.missed_feedback, 0xFFFF_FFFF),
                         cycles=self.cycles)

    def report(self) -> TimingReport:
        mean = self.mean_period_s()
        return TimingReport(cycles=self.cycles, rate_hz=1.0 / mean if mean > 0 else 0.0,
                            period_mean_s=mean, jitter_p50_s=self._percentile(0.50),
                            jitter_p99_s=self._percentile(0.99), jitter_max_s=self.max_late_s,
                            overruns=self.overruns, skipped=self.skipped,
                            overrun_fraction=self.overruns / self.cycles if self.cycles else 0.0)
