"""The twin's own clock for real-time mode: absolute deadlines, skip-ahead after a pause."""
from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable


def run_paced(period_s: float, tick: Callable[[], None], stop: threading.Event) -> int:
    """Call ``tick`` every period_s until ``stop``; return the number of deadlines skipped."""
    t0, n, skipped = time.monotonic(), 0, 0
    while not stop.is_set():
        dt = t0 + n * period_s - time.monotonic()
        if dt > 0:
            time.sleep(dt)
        tick()
        n += 1
        late = time.monotonic() - (t0 + n * period_s)
        if late > 0:
            k = math.floor(late / period_s) + 1
            n, skipped = n + k, skipped + k
    return skipped
