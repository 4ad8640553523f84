"""Point-to-point moves limited by v_max and a_max, with dwells at rest (Sec. 5.3, Figs. 5-7).

Each move is the time-optimal profile under those limits: constant acceleration a_max, a cruise
at v_max if the distance allows (trapezoid), else a triangle; then a dwell. The whole sequence
is stored as segments of constant acceleration, so y_d, y_d' and y_d'' are exactly consistent
(y_d'' is piecewise constant, y_d' piecewise linear, y_d piecewise quadratic). A move is the
protocol's ``Move`` (target_m, v_max_m_s, a_max_m_s2, dwell_s), checked when a sequence takes it.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

from arcdrive.protocol.errors import TrajectoryError
from arcdrive.protocol.messages import Move
from arcdrive.service.trajectory.base import Stroke, TrajectorySample, finite, positive


def check_move(move: Move) -> Move:
    """``move`` (the protocol's ``Move``: the wire's message is the planner's input, no copy)
    when it can be planned; TrajectoryError naming the field otherwise."""
    finite("target_m", move.target_m)
    positive("v_max_m_s", move.v_max_m_s)
    positive("a_max_m_s2", move.a_max_m_s2)
    if finite("dwell_s", move.dwell_s) < 0.0:
        raise TrajectoryError(f"dwell_s = {move.dwell_s}; a dwell >= 0 s is required")
    return move


@dataclass(frozen=True, slots=True)
class _Segment:
    t0_s: float
    y0_m: float
    v0_mps: float
    a_mps2: float
    at_rest: bool


class MoveSequence:
    """Moves one after another from ``start_m``, after ``initial_dwell_s`` at rest there."""

    def __init__(self, start_m: float, moves: tuple[Move, ...] | list[Move], initial_dwell_s: float = 0.5,
                 stroke: Stroke | None = None) -> None:
        self.start_m = finite("start_m", start_m)
        self.moves = tuple(check_move(m) for m in moves)
        if not self.moves:
            raise TrajectoryError("a move sequence needs at least one move")
        if finite("initial_dwell_s", initial_dwell_s) < 0.0:
            raise TrajectoryError(f"initial_dwell_s = {initial_dwell_s}; a dwell >= 0 s is required")
        segments = [_Segment(0.0, self.start_m, 0.0, 0.0, True)]
        t, y = initial_dwell_s, self.start_m
        for move in self.moves:
            t, y = _append_move(segments, t, y, move)
        self._segments = segments
        self._starts = [s.t0_s for s in segments]
        self.duration_s = t
        if stroke is not None:
            stroke.check(*self.extent_m(), "move sequence")

    def extent_m(self) -> tuple[float, float]:
        points = [self.start_m] + [m.target_m for m in self.moves]
        return min(points), max(points)

    def sample(self, t_s: float) -> TrajectorySample:
        i = max(bisect.bisect_right(self._starts, t_s) - 1, 0)
        s = self._segments[i]
        dt = t_s - s.t0_s
        if s.at_rest:
            return TrajectorySample(t_s, s.y0_m, 0.0, 0.0, True)
        return TrajectorySample(t_s, s.y0_m + s.v0_mps * dt + 0.5 * s.a_mps2 * dt * dt,
                                s.v0_mps + s.a_mps2 * dt, s.a_mps2, False)


def _append_move(segments: list[_Segment], t: float, y: float, move: Move) -> tuple[float, float]:
    dist = move.target_m - y
    sign = 1.0 if dist >= 0.0 else -1.0
    d, v, a = abs(dist), move.v_max_m_s, move.a_max_m_s2
    if d > 0.0:
        if d >= v * v / a:            # trapezoid: reaches v_max
            t_acc, t_cruise = v / a, (d - v * v / a) / v
        else:                          # triangle: peak speed sqrt(a d)
            t_acc, t_cruise = math.sqrt(d / a), 0.0
        v_peak = a * t_acc
        segments.append(_Segment(t, y, 0.0, sign * a, False))
        y1 = y + sign * 0.5 * a * t_acc ** 2
        t1 = t + t_acc
        if t_cruise > 0.0:
            segments.append(_Segment(t1, y1, sign * v_peak, 0.0, False))
        y2 = y1 + sign * v_peak * t_cruise
        t2 = t1 + t_cruise
        segments.append(_Segment(t2, y2, sign * v_peak, -sign * a, False))
        t = t2 + t_acc
    segments.append(_Segment(t, move.target_m, 0.0, 0.0, True))
    return t + move.dwell_s, move.target_m
