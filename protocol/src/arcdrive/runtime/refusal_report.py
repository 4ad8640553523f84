"""What a node refused, in its log: a drive that drops frames or commands says so, with why,
and so does the daemon's link of the answers it drops.

The first refusal is logged at once (within ``LOOK_S``), then at most every ``EVERY_S`` with
what was refused since the last line; closing logs the totals. A real drive keeps such
counters in its object dictionary; here the operator reads them in the log. Sans-IO: the
caller passes the time.
"""
from __future__ import annotations

import logging
from collections.abc import Callable

EVERY_S = 10.0
LOOK_S = 0.1                  # the counters are read at most this often (a loop's hot path)


class RefusalReport:
    def __init__(self, what: str, counts: Callable[[], dict[str, int]],
                 why: Callable[[], str | None], log: logging.Logger,
                 every_s: float = EVERY_S) -> None:
        """``counts``: the refusal counters by name; ``why``: the last one's reason."""
        self.what, self._counts, self._why, self.log, self.every_s = what, counts, why, log, every_s
        self._last = counts()
        self._total = sum(self._last.values())
        self._due_s = self._look_s = float("-inf")
        self.lines = 0                        # warning lines logged

    def check(self, now_s: float) -> None:
        """A line if something was refused since the last and the last is ``every_s`` old."""
        if now_s < self._due_s or now_s < self._look_s:
            return
        self._look_s = now_s + LOOK_S
        counts = self._counts()
        total = sum(counts.values())
        if total == self._total:
            return
        delta = {k: v - self._last.get(k, 0) for k, v in counts.items()}
        self.log.warning("%s refused: %s; the last: %s", self.what,
                         ", ".join(f"{k} {d}" for k, d in delta.items() if d),
                         self._why() or "not told", extra={"refused": delta})
        self._last, self._total, self._due_s = counts, total, now_s + self.every_s
        self.lines += 1

    def close(self) -> None:
        """The totals, if anything was refused while serving."""
        counts = self._counts()
        if any(counts.values()):
            self.log.info("%s refused while serving: %s", self.what,
                          ", ".join(f"{k} {v}" for k, v in counts.items() if v),
                          extra={"refused_total": counts})
