"""Optional real-time settings for a thread and the threads it starts: CPU pinning,
SCHED_FIFO, timer slack. Each falls back with a log line when the machine does not permit it.
Shared by the daemon (its loop thread, and the process before zenoh starts its threads) and
the twin (its process), so it lives here, below both; it touches no wire format."""
from __future__ import annotations

import ctypes
import logging
import os

log = logging.getLogger("arcdrive.realtime")
_PR_SET_TIMERSLACK = 29


def apply(cpu: int | None, fifo_priority: int | None) -> dict[str, bool]:
    """Call from the thread itself (affinity and policy are per thread on Linux; threads it
    starts afterwards inherit both, which is how zenoh's threads get them)."""
    done = {"pinned": False, "fifo": False, "timerslack": False}
    if cpu is not None:
        try:
            os.sched_setaffinity(0, {cpu})
            done["pinned"] = True
        except (OSError, ValueError) as err:
            log.warning("cpu pinning to %s refused (%s); running unpinned", cpu, err)
    if fifo_priority is not None:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(fifo_priority))
            done["fifo"] = True
        except (OSError, AttributeError) as err:
            log.warning("SCHED_FIFO priority %s refused (%s); staying on SCHED_OTHER",
                        fifo_priority, err)
    try:  # 1 ns slack: sleeps end at the requested time instead of up to 50 µs later
        libc = ctypes.CDLL(None, use_errno=True)
        done["timerslack"] = libc.prctl(_PR_SET_TIMERSLACK, 1, 0, 0, 0) == 0
    except (OSError, AttributeError):
        pass
    return done
