"""Seeded fault schedules on a stream of frames, shared by the daemon's ``FaultyLink`` (feedback
as the loop receives it) and the twin's ``FaultyPublisher`` (frames before they reach zenoh).

Sans-IO and deterministic: frame k (one offer per step) draws loss, corruption, reordering and
duplication once each, in that order, whatever happens to it, so the same seed and frames give
the same faults. A frame offered at step k arrives at k + delay; a reordered one 1.5 steps
later (after its successor); a duplicate's copy 1.5 steps after the frame. ``due(k)`` hands out
what arrives in [k, k + 1), in arrival order.

    s = FaultSchedule(loss_p=0.01, delay=0, duplicate_p=0, reorder_p=0, corrupt_p=0, seed=7)
    s.offer(k, frame, corrupt=lambda f, rng: ...)   # None from corrupt: the frame is lost
    for f in s.due(k): ...
"""
from __future__ import annotations

import random
from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar("T")
# what the schedule itself counts; a corrupt callback counts its own outcome
KINDS = ("lost", "blackout_lost", "delayed", "duplicated", "reordered")


def corrupt_bytes(data: bytes, rng: random.Random) -> bytes:
    """``data`` with 1-3 bytes XORed by non-zero masks (so every result differs from ``data``)."""
    out = bytearray(data)
    for _ in range(rng.randint(1, 3)):
        out[rng.randrange(len(out))] ^= rng.randint(1, 255)
    return bytes(out)


class FaultSchedule(Generic[T]):
    """The faults of one seeded plan on frames of type T. ``injected`` counts each of
    ``KINDS`` (into the caller's dict when given, beside its own kinds); ``rng`` is the plan's
    one source of randomness (a caller drawing other faults, such as lost commands, draws from
    it too, so one seed fixes them all)."""

    def __init__(self, *, loss_p: float, delay: int, duplicate_p: float, reorder_p: float,
                 corrupt_p: float, seed: int, max_consecutive_loss: int = 0,
                 injected: dict[str, int] | None = None) -> None:
        self.loss_p, self.delay, self.duplicate_p = loss_p, delay, duplicate_p
        self.reorder_p, self.corrupt_p = reorder_p, corrupt_p
        self.max_consecutive_loss = max_consecutive_loss   # > 0: random losses stop after this many in a row
        self.rng = random.Random(seed)
        self.injected = dict.fromkeys(KINDS, 0) if injected is None else injected
        self._in_row = 0                                    # random losses in a row
        self._order = 0
        self._pending: list[tuple[float, int, T]] = []      # (arrival, order, frame)

    def offer(self, k: int, frame: T, corrupt: Callable[[T, random.Random], T | None],
              blackout: bool = False) -> None:
        """Frame ``k`` enters the schedule (or is lost). ``corrupt(frame, rng)`` gives the
        corrupted frame, or None when a receiver would refuse it (it is then lost);
        ``blackout``: lost whatever the draws (they are drawn all the same)."""
        n = self.injected
        lose, corrupted, reorder, dup = (self.rng.random(), self.rng.random(), self.rng.random(),
                                         self.rng.random())
        if blackout:
            n["blackout_lost"] += 1
            return
        cap = self.max_consecutive_loss
        if lose < self.loss_p and (cap <= 0 or self._in_row < cap):
            self._in_row += 1
            n["lost"] += 1
            return
        self._in_row = 0
        if corrupted < self.corrupt_p:
            out = corrupt(frame, self.rng)
            if out is None:
                return
            frame = out
        arrival = float(k + self.delay)
        if self.delay:
            n["delayed"] += 1
        if reorder < self.reorder_p:
            arrival += 1.5
            n["reordered"] += 1
        self._push(arrival, frame)
        if dup < self.duplicate_p:
            n["duplicated"] += 1
            self._push(arrival + 1.5, frame)

    def due(self, k: int) -> list[T]:
        """The frames that arrive in [k, k + 1), first arrival first; they leave the schedule."""
        due = sorted(p for p in self._pending if p[0] < k + 1)
        if due:
            self._pending = [p for p in self._pending if p[0] >= k + 1]
        return [p[2] for p in due]

    def _push(self, arrival: float, frame: T) -> None:
        self._order += 1
        self._pending.append((arrival, self._order, frame))
