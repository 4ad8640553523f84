"""Rate budgets for what clients send (sans-IO: the caller passes the time).

A token bucket per axis and one per client session on that axis: a session that floods spends
its own budget and then the axis', never another axis' (each axis has its own subscribers and
drain threads, see ``intake``). Payloads beyond the budget are counted and dropped before
decoding. The safety commands (EmergencyStop, Disable, Stop) are never charged.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Rate:
    per_s: float   # sustained
    burst: int     # taken at once from a full bucket


COMMANDS_AXIS = Rate(2000.0, 200)    # commands decoded per axis (the loop takes 20,000/s)
COMMANDS_SESSION = Rate(500.0, 100)  # of which one client session may use
QUERIES_AXIS = Rate(200.0, 50)       # queries answered per axis (`arcdrive status` asks 1-3)
QUERIES_SESSION = Rate(50.0, 20)     # of which one client session may use
SESSIONS_TRACKED = 4096              # session buckets kept per axis; the least recent goes first


class Bucket:
    __slots__ = ("rate", "tokens", "t_s")

    def __init__(self, rate: Rate, t_s: float) -> None:
        self.rate, self.tokens, self.t_s = rate, float(rate.burst), t_s

    def _refill(self, t_s: float) -> None:
        self.tokens = min(float(self.rate.burst), self.tokens + max(t_s - self.t_s, 0.0) * self.rate.per_s)
        self.t_s = t_s

    def available(self, t_s: float) -> bool:
        self._refill(t_s)
        return self.tokens >= 1.0

    def take(self, t_s: float) -> bool:
        self._refill(t_s)
        if self.tokens < 1.0:
            return False
        self.tokens -= 1.0
        return True

    def wait_s(self, t_s: float) -> float:
        """How long until one token is there (0 if now)."""
        self._refill(t_s)
        return 0.0 if self.tokens >= 1.0 else (1.0 - self.tokens) / self.rate.per_s


class Budget:
    """One axis' budget: the axis bucket and a bucket per session (not thread-safe: one per
    drain thread, or guarded by the caller)."""

    def __init__(self, axis: Rate, session: Rate, t_s: float) -> None:
        self.axis = Bucket(axis, t_s)
        self.session_rate = session
        self.sessions: OrderedDict[int, Bucket] = OrderedDict()   # least recently seen first
        self.dropped_axis = self.dropped_session = 0

    def take(self, session_id: int, t_s: float) -> bool:
        """Charge one payload of ``session_id``; False (counted) if either budget is spent."""
        bucket = self.sessions.get(session_id)
        if bucket is None:
            if len(self.sessions) >= SESSIONS_TRACKED:
                self.sessions.popitem(last=False)
            bucket = self.sessions[session_id] = Bucket(self.session_rate, t_s)
        else:
            self.sessions.move_to_end(session_id)
        if not bucket.available(t_s):
            self.dropped_session += 1
            return False
        if not self.axis.take(t_s):
            self.dropped_axis += 1
            return False
        bucket.take(t_s)
        return True
