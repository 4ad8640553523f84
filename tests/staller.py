"""A process stalled on purpose: SIGSTOP, a measured pause, SIGCONT (the ride-through tests of
the daemon, the twin and the router)."""
from __future__ import annotations

import contextlib
import os
import signal
import threading
import time


class Staller(threading.Thread):
    """SIGSTOP ``pid`` for ``pause_s``, ``count`` times, ``every_s`` apart, from ``first_s``
    after start; ``paused_ms`` gets each pause as measured; SIGCONT whatever happens."""

    def __init__(self, pid: int, pause_s: float, count: int, every_s: float = 1.5,
                 first_s: float = 2.0) -> None:
        super().__init__(name="staller", daemon=True)
        self.pid, self.pause_s, self.count = pid, pause_s, count
        self.every_s, self.first_s = every_s, first_s
        self.paused_ms: list[float] = []

    def run(self) -> None:
        time.sleep(self.first_s)
        for _ in range(self.count):
            t0 = time.monotonic()
            try:
                os.kill(self.pid, signal.SIGSTOP)
                time.sleep(self.pause_s)
            finally:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(self.pid, signal.SIGCONT)
            self.paused_ms.append((time.monotonic() - t0) * 1e3)
            time.sleep(self.every_s)
