"""The EMPS rig's own position/velocity loop, as its data show it (Janot, Gautier & Brunot 2019).

    u_k = sat_10V( k_v (k_p (q_r,k − q_k) − v_k) ),   v_k = (q̄_k − q̄_{k−1}) / T,
    q̄_k = 0.5 q_k + 0.5 q_{k−1}   (the (0.5, 0.5) position filter)

computed from the position of the same sample and held over it. The gains are fitted to
``control_V`` of the estimation run by least squares on (q_r − q, v): k_p k_v = 38 987.6 V/m,
k_v = 243.395 V/(m/s), leaving a relative residual of 0.24 % (``tests/compose``
re-derives them); the published loop has k_v = 243.45.
"""
from __future__ import annotations

from dataclasses import dataclass

from arcdrive.service.trajectory.base import TrajectorySample


@dataclass(frozen=True, slots=True)
class EmpsGains:
    k_p_per_s: float = 160.18          # position gain, 1/s
    k_v_v_per_m_s: float = 243.40      # velocity gain, V/(m/s)
    limit_V: float = 10.0              # the amplifier's input saturation, V


class EmpsController:
    """``reset(y0, v0)`` then ``step(y, ref) -> u_V`` once per sample."""

    name = "emps"

    def __init__(self, gains: EmpsGains = EmpsGains(), sample_period_s: float = 1e-3) -> None:
        self.gains, self.T = gains, sample_period_s
        self._y_prev = self._f_prev = 0.0

    def reset(self, y0_m: float, v0_mps: float = 0.0) -> None:
        # as if the stage had moved at v0 before the first sample
        self._y_prev = y0_m - v0_mps * self.T
        self._f_prev = y0_m - 1.5 * v0_mps * self.T   # the filtered position one sample back

    def step(self, y_m: float, ref: TrajectorySample) -> float:
        g = self.gains
        f = 0.5 * (y_m + self._y_prev)
        v = (f - self._f_prev) / self.T
        self._y_prev, self._f_prev = y_m, f
        u = g.k_v_v_per_m_s * (g.k_p_per_s * (ref.y_m - y_m) - v)
        return min(max(u, -g.limit_V), g.limit_V)
