"""How long the drive's answers take: from the instant a command (SYNC n) left to the instant
its answer reached this process, sans-IO (the link passes both times it measured)."""
from __future__ import annotations

import numpy as np

BIN_S = 10e-6          # 10 µs bins ...
BINS = 2_000           # ... up to 20 ms; later answers land in the last bin


class AnswerLatency:
    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.count = 0
        self.max_s = 0.0
        self._hist = np.zeros(BINS, dtype=np.int64)

    def add(self, latency_s: float) -> None:
        latency_s = max(latency_s, 0.0)
        self._hist[min(int(latency_s / BIN_S), BINS - 1)] += 1
        self.max_s = max(self.max_s, latency_s)
        self.count += 1

    def percentile_s(self, q: float) -> float:
        """The upper edge of the bin holding quantile ``q`` (0 when nothing was counted)."""
        if self.count == 0:
            return 0.0
        return (int(np.searchsorted(np.cumsum(self._hist), q * self.count)) + 1) * BIN_S

    def later_than(self, limit_s: float) -> float:
        """The fraction of answers that took longer than ``limit_s`` (to a bin)."""
        if self.count == 0:
            return 0.0
        return float(self._hist[int(limit_s / BIN_S):].sum()) / self.count
