"""The loop's clock, injected: the real monotonic clock, and a fake one tests drive by hand."""
from __future__ import annotations

import threading
import time
from typing import Protocol


class Clock(Protocol):
    def now_s(self) -> float: ...

    def sleep_until(self, t_s: float, exact: bool = True) -> None:
        """Return at ``t_s`` or later (never earlier); ``exact``: as close to it as the clock
        can (a real clock may spin for it)."""
        ...


class MonotonicClock:
    """time.monotonic with a sleep that wakes ``spin_s`` early and busy-waits the rest.

    The sleep's own overshoot (timer slack, the scheduler) is the loop's jitter; spinning the
    last tens of µs trades CPU for accuracy.
    """

    def __init__(self, spin_s: float = 0.0) -> None:
        self.spin_s = spin_s

    def now_s(self) -> float:
        return time.monotonic()

    def sleep_until(self, t_s: float, exact: bool = True) -> None:
        dt = t_s - time.monotonic() - (self.spin_s if exact else 0.0)
        if dt > 0:
            time.sleep(dt)
        while time.monotonic() < t_s:
            pass


class FakeClock:
    """Time moves only when told: ``sleep_until`` jumps to the deadline, ``advance`` simulates
    work or a pause. Every sleep is recorded so tests can check the deadlines themselves."""

    def __init__(self, t0_s: float = 0.0) -> None:
        self.t_s = t0_s
        self.sleeps: list[float] = []
        self._lock = threading.Lock()

    def now_s(self) -> float:
        with self._lock:
            return self.t_s

    def sleep_until(self, t_s: float, exact: bool = True) -> None:
        with self._lock:
            self.sleeps.append(t_s)
            self.t_s = max(self.t_s, t_s)

    def advance(self, dt_s: float) -> None:
        with self._lock:
            self.t_s += dt_s
