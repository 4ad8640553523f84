"""Telling a real-time failure caused by the host from one caused by arcdrive.

On this virtual machine the host stops a virtual CPU now and then (BENCHMARKS.md, "host
stalls": 0.2-1.1 a second of about 7 ms on a quiet day, 5-6 a second of up to 22 ms at worst).
While the daemon's CPU is stopped the drive holds the last command, and two stalls in a row
can take the tracking error past any limit. No setting of ours removes that.

``HostWatch`` runs the stall probe (``arcdrive.clients.compose.host_stalls``, SCHED_FIFO 90 on
every CPU, in its own process) beside a real-time test. ``blame_host`` turns a failure into
an expected failure only if the probe saw stalls long enough to cause it, and names them; a
failure without such stalls fails as any other.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

BLAME_MS = 5.0      # a gap this long (4 ms of stall beside the 1 ms nap) holds a command for
                    # 10 cycles of the 0.4 ms loop


class HostWatch:
    def __init__(self, limit_s: float = 900.0) -> None:
        self.limit_s = limit_s
        self.stalls: list[tuple[int, float, float]] = []   # (cpu, t_s monotonic, ms)
        self._p: subprocess.Popen | None = None

    def __enter__(self) -> "HostWatch":
        self.t0_s = time.monotonic()
        self._p = subprocess.Popen([sys.executable, "-m", "arcdrive.clients.compose.host_stalls",
                                    str(self.limit_s)], stdout=subprocess.PIPE, text=True,
                                   start_new_session=True)
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def stop(self) -> None:
        if self._p is None:
            return
        p, self._p = self._p, None
        try:
            os.killpg(p.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass                                  # it ended at its limit: its lines are there
        out, _ = p.communicate(timeout=10)
        for line in out.splitlines():
            if line and not line.startswith("#"):
                cpu, t_s, ms = line.split()
                self.stalls.append((int(cpu), float(t_s), float(ms)))

    def long_ones(self, t0_s: float = 0.0, t1_s: float = float("inf"),
                  over_ms: float = BLAME_MS) -> list[tuple[int, float, float]]:
        """The stalls of ``over_ms`` or more that ended between ``t0_s`` and ``t1_s``."""
        self.stop()
        return [s for s in self.stalls if s[2] >= over_ms and t0_s <= s[1] <= t1_s]

    def text(self, t0_s: float = 0.0, t1_s: float = float("inf"), over_ms: float = BLAME_MS) -> str:
        long = self.long_ones(t0_s, t1_s, over_ms)
        if not long:
            return f"no host stall of {over_ms:g} ms or more"
        return (f"{len(long)} host stall(s) of {over_ms:g} ms or more while it ran (max "
                f"{max(s[2] for s in long):.1f} ms; {len(self.stalls)} over 2 ms in the test's "
                f"{time.monotonic() - self.t0_s:.0f} s)")


def blame_host(watch: HostWatch, err: BaseException, t0_s: float = 0.0,
               t1_s: float = float("inf"), over_ms: float = BLAME_MS) -> None:
    """Inside ``except``: an expected failure naming the host's stalls, if any of ``over_ms``
    or more (long enough to cause it) ended between ``t0_s`` and ``t1_s`` (the failing step);
    otherwise return, for the caller to re-raise."""
    if watch.long_ones(t0_s, t1_s, over_ms):
        pytest.xfail(f"the host stopped the virtual CPUs ({watch.text(t0_s, t1_s, over_ms)}), "
                     f"the host stalled: {err}"[:600])


def require(watch: HostWatch, ok: bool, what: str) -> None:
    """An assertion the host's stalls may excuse (``blame_host`` over the whole test)."""
    if not ok:
        blame_host(watch, AssertionError(what))
        raise AssertionError(what)
