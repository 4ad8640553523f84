"""Every drive sample reaches the master once, in order, sans-IO: the drive's ring and the
master's reassembly.

The drive keeps each SYNC's sample (``messages.DriveSample``) in a ``SampleRing`` until the
master acknowledges it; every answer carries the ring's samples after the last acknowledged
SYNC, up to ``limit``, oldest first. So one late or lost answer loses nothing: the next one
carries its samples again. The master's ``Reassembly`` takes the answers as they come (late,
duplicated, overtaken by their successors) and hands on each SYNC's sample exactly once, in
order; the SYNC it has handed on last is the acknowledgement its next command carries.
A full ring keeps its oldest samples and refuses the newer ones (counted ``overflow``): a
master silent for longer than the ring gets the beginning of the silence, which holds what
happened (the drive's own stop), and the time after it is a gap that ``Reassembly`` counts as
``lost``: a recording then says where it has no data, never fills it.
"""
from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from typing import Generic, Protocol, TypeVar

RING_SAMPLES = 2500             # 1 s at 2.5 kHz: a horizon, the drive's own stop, and its rest


class HasSync(Protocol):
    @property
    def sync(self) -> int: ...


S = TypeVar("S", bound=HasSync)


class SampleRing(Generic[S]):
    """The drive's side: samples since the master's acknowledgement, the newest ``capacity``."""

    def __init__(self, capacity: int = RING_SAMPLES) -> None:
        self._ring: deque[S] = deque()
        self.capacity = capacity
        self.acked: int | None = None
        self.overflow = 0                 # samples refused: the ring was full

    def push(self, sample: S) -> None:
        if len(self._ring) >= self.capacity:
            self.overflow += 1
            return
        self._ring.append(sample)

    def ack(self, sync: int) -> None:
        """The master has every sample up to ``sync``: they need not be sent again. An
        acknowledgement older than the last one (a command overtaken) changes nothing."""
        if self.acked is not None and sync <= self.acked:
            return
        self.acked = sync
        while self._ring and self._ring[0].sync <= sync:
            self._ring.popleft()

    def pending(self, limit: int) -> tuple[S, ...]:
        """The oldest ``limit`` samples not yet acknowledged, in order."""
        return tuple(self._ring[i] for i in range(min(limit, len(self._ring))))


class Reassembly(Generic[S]):
    """The master's side: each SYNC's sample once, in order, whatever the answers' order."""

    def __init__(self) -> None:
        self.last: int | None = None      # the newest SYNC handed on: the acknowledgement
        self.duplicates = 0               # samples already handed on, dropped
        self.lost = 0                     # SYNCs skipped because no answer carried them

    def take(self, samples: Iterable[S]) -> list[S]:
        """The samples of one answer; returns those not handed on before, in SYNC order."""
        out: list[S] = []
        for s in sorted(samples, key=lambda x: x.sync):
            if self.last is not None and s.sync <= self.last:
                self.duplicates += 1
                continue
            if self.last is not None and s.sync > self.last + 1:
                self.lost += s.sync - self.last - 1
            out.append(s)
            self.last = s.sync
        return out
