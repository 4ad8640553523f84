"""The paper's sinusoid y_r = A sin(w t) + offset (Sec. 5.3), started and ended smoothly.

Smooth start and end (law/PAPER.md item 8): the amplitude is ramped in by the quintic smoothstep
s(r) = 10 r^3 - 15 r^4 + 6 r^5, r = t / T_ramp, and out the same way over the last T_ramp, so
y_d, y_d' and y_d'' start and end at rest (y_d = offset) and y_d'' is continuous: the hold
that follows the end is no step. Between the ramps it is exactly the paper's sinusoid.
Derivatives are exact (product rule), not differenced.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from arcdrive.service.trajectory.base import Stroke, TrajectorySample, finite, positive


@dataclass(frozen=True, slots=True)
class Sine:
    amplitude_m: float = 0.05
    omega_rad_s: float = 4.0
    offset_m: float = 0.0
    duration_s: float = 20.0
    ramp_s: float = 1.0

    def __post_init__(self) -> None:
        finite("amplitude_m", self.amplitude_m)
        positive("omega_rad_s", self.omega_rad_s)
        finite("offset_m", self.offset_m)
        positive("duration_s", self.duration_s)
        if finite("ramp_s", self.ramp_s) < 0.0:
            positive("ramp_s", self.ramp_s)

    def checked(self, stroke: Stroke) -> "Sine":
        stroke.check(*self.extent_m(), "sinusoid")
        return self

    def extent_m(self) -> tuple[float, float]:
        a = abs(self.amplitude_m)
        return self.offset_m - a, self.offset_m + a

    def _ramp(self, t_s: float) -> tuple[float, float, float]:
        """s(t / T_ramp) and its first two time derivatives; 1 past the ramp."""
        if t_s >= self.ramp_s:
            return 1.0, 0.0, 0.0
        r = max(t_s, 0.0) / self.ramp_s
        return (r * r * r * (10.0 + r * (-15.0 + 6.0 * r)),
                30.0 * r * r * (1.0 - r) ** 2 / self.ramp_s,
                60.0 * r * (1.0 - r) * (1.0 - 2.0 * r) / self.ramp_s ** 2)

    def sample(self, t_s: float) -> TrajectorySample:
        w, amp = self.omega_rad_s, self.amplitude_m
        sn, cs = math.sin(w * t_s), math.cos(w * t_s)
        g1, dg1, ddg1 = self._ramp(t_s)                      # in
        g2, dg2, ddg2 = self._ramp(self.duration_s - t_s)    # out: d/dt flips the sign of dg2
        g = g1 * g2
        dg = dg1 * g2 - g1 * dg2
        ddg = ddg1 * g2 - 2.0 * dg1 * dg2 + g1 * ddg2
        y = amp * g * sn
        v = amp * (dg * sn + g * w * cs)
        a = amp * (ddg * sn + 2.0 * dg * w * cs - g * w * w * sn)
        return TrajectorySample(t_s, self.offset_m + y, v, a, False)
