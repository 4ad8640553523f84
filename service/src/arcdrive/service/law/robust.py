"""The robust feedback u_s = -k_s' p of eq. (38)."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class RobustGains:
    """Gains of eq. (38) with the paper's values (Sec. 5.3)."""

    k_p1: float = 20.0          # V/(m/s)
    k_p2: float = 30.0          # V/(m/s)
    epsilon: float = 10.0       # eps', V*(m/s) ... the attenuation level of eq. (25)
    p0_mps: float = 0.02        # p_0
    c: float = 2e5              # V/(m/s)^3, applied only while |p| > p_0
    delta_d_V: float = 0.1      # delta_d of eq. (9): our bound on |d - d_n| (paper leaves it open)


def h_bound(theta_range_norm: float, phi_norm: float, delta_d_V: float) -> float:
    """h = ||theta_M|| ||phi_d|| + delta_d, the smallest h allowed after eq. (25)."""
    return theta_range_norm * phi_norm + delta_d_V


def ks_prime(p_mps: float, h: float, g: RobustGains) -> float:
    """k_s' = max{k_p1 + h^2/(4 eps'), k_p2 + c (|p| - p0)^2}, c = 0 while |p| <= p0 (eq. 38)."""
    excess = abs(p_mps) - g.p0_mps
    nonlinear = g.k_p2 + (g.c * excess * excess if excess > 0.0 else 0.0)
    return max(g.k_p1 + h * h / (4.0 * g.epsilon), nonlinear)


def norm(values: list[float]) -> float:
    return math.sqrt(sum(v * v for v in values))
