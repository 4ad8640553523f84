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
    ks_max: float = 60.0        # V/(m/s), ours: the cap on k_s' (see ``ks_prime``)


def h_bound(theta_range_norm: float, phi_norm: float, delta_d_V: float) -> float:
    """h = ||theta_M|| ||phi_d|| + delta_d, the smallest h allowed after eq. (25)."""
    return theta_range_norm * phi_norm + delta_d_V


def ks_prime(p_mps: float, h: float, g: RobustGains) -> float:
    """k_s' = max{k_p1 + h^2/(4 eps'), k_p2 + c (|p| - p0)^2}, c = 0 while |p| <= p0 (eq. 38),
    capped at ``ks_max``.

    The cap is ours: a drive computes u from the position of the previous SYNC (one cycle of
    computation delay, ``protocol.can.cyclic``), and with that delay the sampled loop of the
    paper's stage (M = 0.06, k1 = 400, T_s = 0.4 ms) is stable only up to k_s' ~ 95 V/(m/s)
    (spectral radius 1.0; 255 without the delay). The quadratic branch passes that at
    |p| = 0.037 m/s, after a loop pause for instance, and would then make its own error grow.
    At 60 the radius is 0.88. The paper's runs never reach the cap (|p| stays below 0.03)."""
    excess = abs(p_mps) - g.p0_mps
    nonlinear = g.k_p2 + (g.c * excess * excess if excess > 0.0 else 0.0)
    return min(max(g.k_p1 + h * h / (4.0 * g.epsilon), nonlinear), g.ks_max)


def norm(values: list[float]) -> float:
    return math.sqrt(sum(v * v for v in values))
