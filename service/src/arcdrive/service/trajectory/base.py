"""What every trajectory provides, and the stroke it must stay inside."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol

from arcdrive.protocol.errors import TrajectoryError


class TrajectorySample(NamedTuple):
    """The desired motion at one instant: y_d, its first two derivatives, and whether it rests."""

    t_s: float
    y_m: float          # y_d
    v_mps: float        # y_d'
    a_mps2: float       # y_d''
    at_rest: bool       # True while the desired trajectory is standing still (dwells)


class Trajectory(Protocol):
    duration_s: float

    def sample(self, t_s: float) -> TrajectorySample: ...

    def extent_m(self) -> tuple[float, float]:
        """Lowest and highest y_d the trajectory visits."""
        ...


@dataclass(frozen=True, slots=True)
class Stroke:
    """Soft travel limits that every trajectory is checked against before it is accepted."""

    min_m: float = -0.19   # 10 mm inside the 0.4 m stroke's hard stops
    max_m: float = 0.19

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min_m) and math.isfinite(self.max_m) and self.min_m < self.max_m):
            raise TrajectoryError(f"stroke [{self.min_m}, {self.max_m}] m: need finite min_m < max_m")

    def check(self, lo_m: float, hi_m: float, what: str) -> None:
        if lo_m < self.min_m or hi_m > self.max_m:
            raise TrajectoryError(
                f"{what} spans [{lo_m:.6g}, {hi_m:.6g}] m, beyond the stroke [{self.min_m:.6g}, "
                f"{self.max_m:.6g}] m; keep every position inside the stroke")


def finite(name: str, value: float) -> float:
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise TrajectoryError(f"{name} = {value!r}; a finite number is required")
    return float(value)


def positive(name: str, value: float) -> float:
    if finite(name, value) <= 0.0:
        raise TrajectoryError(f"{name} = {value!r}; a value > 0 is required")
    return float(value)
