"""Sequence-gap detection over the header seq of one publisher and key (u32, wraps). Sans-IO."""
from __future__ import annotations

from dataclasses import dataclass

_MOD = 1 << 32
_HALF = 1 << 31


@dataclass(frozen=True, slots=True)
class Gap:
    """Messages ``first``..``last`` (inclusive, mod 2**32) never arrived."""

    first: int
    last: int
    count: int

    def __str__(self) -> str:
        span = f"seq {self.first}" if self.count == 1 else f"seq {self.first}..{self.last}"
        return f"{span} missing ({self.count} message{'s' if self.count != 1 else ''})"


@dataclass(frozen=True, slots=True)
class Discontinuity:
    """A seq at or behind the expected one: a duplicate, a reordering or a publisher restart."""

    expected: int
    got: int

    def __str__(self) -> str:
        return f"seq went back to {self.got} where {self.expected} was expected (restart?)"


class SeqTracker:
    """``feed(seq)`` returns None when seq is the next one, else the Gap or Discontinuity."""

    def __init__(self) -> None:
        self.expected: int | None = None
        self.gaps: list[Gap] = []
        self.discontinuities: list[Discontinuity] = []
        self.received = 0

    @property
    def missing(self) -> int:
        return sum(g.count for g in self.gaps)

    def feed(self, seq: int) -> Gap | Discontinuity | None:
        self.received += 1
        expected, self.expected = self.expected, (seq + 1) % _MOD
        if expected is None or seq == expected:
            return None
        ahead = (seq - expected) % _MOD
        if ahead < _HALF:
            gap = Gap(expected, (seq - 1) % _MOD, ahead)
            self.gaps.append(gap)
            return gap
        jump = Discontinuity(expected, seq)
        self.discontinuities.append(jump)
        return jump
