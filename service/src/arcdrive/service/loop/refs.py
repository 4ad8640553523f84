"""The small reference generators the loop needs besides the commanded trajectories: hold a
position, decelerate to rest (Stop), and end a finite trajectory in a hold."""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from arcdrive.service.trajectory import Trajectory, TrajectorySample


@dataclass(frozen=True, slots=True)
class HoldAt:
    y_m: float
    duration_s: float = math.inf

    def sample(self, t_s: float) -> TrajectorySample:
        return TrajectorySample(t_s, self.y_m, 0.0, 0.0, True)

    def extent_m(self) -> tuple[float, float]:
        return self.y_m, self.y_m


@dataclass(frozen=True, slots=True)
class Decel:
    """From (y0, v0) at constant deceleration to rest, then hold."""

    y0_m: float
    v0_mps: float
    decel_mps2: float

    @property
    def duration_s(self) -> float:
        return abs(self.v0_mps) / self.decel_mps2

    def sample(self, t_s: float) -> TrajectorySample:
        a = -math.copysign(self.decel_mps2, self.v0_mps) if self.v0_mps else 0.0
        t = min(max(t_s, 0.0), self.duration_s)
        y = self.y0_m + self.v0_mps * t + 0.5 * a * t * t
        if t_s >= self.duration_s:
            return TrajectorySample(t_s, y, 0.0, 0.0, True)
        return TrajectorySample(t_s, y, self.v0_mps + a * t, a, False)

    def extent_m(self) -> tuple[float, float]:
        end = self.sample(self.duration_s).y_m
        return min(self.y0_m, end), max(self.y0_m, end)


class Segment:
    """A trajectory that starts at the first cycle that samples it (so one accepted while the
    drive is still being enabled loses no samples), or at ``start_n`` when given; after its
    duration it holds its end. Before ``start_n`` it is the segment ``before`` it (the split
    exchange's drive already ran those SYNCs: a new trajectory starts after them). ``anchor``
    makes the trajectory from the state of ``before`` at its start, for one that begins from
    it (a Stop decelerates from where it is and how fast, a Hold holds there): started again
    later (``restart``), it is made again from that state at its new start. ``commanded``: a
    client's trajectory (a Hold included), whose start the split exchange's drive is told, as
    against the loop's own holds (at an Enable, while open), which the drive takes any time."""

    def __init__(self, trajectory: Trajectory, period_s: float, start_n: int | None = None,
                 before: Segment | None = None,
                 anchor: Callable[[TrajectorySample], Trajectory] | None = None,
                 commanded: bool = False) -> None:
        self.trajectory, self.period_s, self.commanded = trajectory, period_s, commanded
        self.start_n: int | None = None
        self.n_end: int | None = None
        self._end: TrajectorySample | None = None
        self._before = before
        self._anchor = anchor
        if start_n is not None:
            self._begin(start_n)

    def _begin(self, n: int) -> None:
        self.start_n = n
        d = self.trajectory.duration_s
        self.n_end = n + math.ceil(d / self.period_s - 1e-9) if math.isfinite(d) else None

    def sample(self, n: int) -> TrajectorySample:
        """y_d at grid index n; time since start is (n - start_n) T exactly, as in a batch run."""
        if self.start_n is None:
            self._begin(n)
        if self._before is not None and n < self.start_n:
            return self._before.sample(n)
        t = (n - self.start_n) * self.period_s
        if self.n_end is not None and n >= self.n_end:
            if self._end is None:
                end = self.trajectory.sample(self.trajectory.duration_s)
                self._end = TrajectorySample(0.0, end.y_m, 0.0, 0.0, True)
            return self._end._replace(t_s=t)
        return self.trajectory.sample(t)

    def restart(self, n: int, hold_y_m: float | None = None) -> None:
        """Start at SYNC n instead (the drive ran the SYNCs before it with what came before);
        a segment with nothing before it holds ``hold_y_m`` until then, where the drive was;
        one with an ``anchor`` is made again from what came before at SYNC n."""
        if self._before is None and hold_y_m is not None:
            self._before = Segment(HoldAt(hold_y_m), self.period_s)
        elif self._before is not None and self._anchor is not None:
            self.trajectory, self._end = self._anchor(self._before.sample(n)), None
        self._begin(n)

    def begun(self, n: int) -> None:
        """The master's own cycle reached SYNC n: what came before is no longer sampled."""
        if self._before is not None and self.start_n is not None and n >= self.start_n:
            self._before = None

    def active(self, n: int) -> bool:
        if self._before is not None and self.start_n is not None and n < self.start_n:
            return self._before.active(n)
        return (self.n_end is None or n < self.n_end) and not isinstance(self.trajectory, HoldAt)
