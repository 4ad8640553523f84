"""What a node refused, in its log: a drive that drops frames or commands says so, with why.

The first refusal is logged at once, then at most every ``EVERY_S`` with what was refused
since the last line; closing logs the totals. A real drive keeps such counters in its object
dictionary; the twin's operator reads them here. Sans-IO: the caller passes the time.
"""
from __future__ import annotations

import logging
from collections.abc import Callable

log = logging.getLogger("arcdrive.twin")

EVERY_S = 10.0


class RefusalReport:
    def __init__(self, what: str, counts: Callable[[], dict[str, int]],
                 why: Callable[[], str | None], every_s: float = EVERY_S) -> None:
        """``counts``: the node's refusal counters by name; ``why``: the last one's reason."""
        self.what, self._counts, self._why, self.every_s = what, counts, why, every_s
        self._last = counts()
        self._total = sum(self._last.values())
        self._due_s = float("-inf")
        self.lines = 0                        # warning lines logged

    def check(self, now_s: float) -> None:
        """A line if something was refused since the last and the last is ``every_s`` old."""
        if now_s < self._due_s:
            return
        counts = self._counts()
        total = sum(counts.values())
        if total == self._total:
            return
        since = ", ".join(f"{k} {v - self._last.get(k, 0)}" for k, v in counts.items()
                          if v != self._last.get(k, 0))
        log.warning("%s refused: %s; the last: %s", self.what, since, self._why() or "not told",
                    extra={"refused": {k: v - self._last.get(k, 0) for k, v in counts.items()}})
        self._last, self._total, self._due_s = counts, total, now_s + self.every_s
        self.lines += 1

    def close(self) -> None:
        """The totals, if anything was refused while serving."""
        counts = self._counts()
        if any(counts.values()):
            log.info("%s refused while serving: %s", self.what,
                     ", ".join(f"{k} {v}" for k, v in counts.items() if v),
                     extra={"refused_total": counts})
