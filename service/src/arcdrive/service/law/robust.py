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
    p0_m_s: float = 0.02        # p_0
    c: float = 2e5              # V/(m/s)^3, applied only while |p| > p_0
    delta_d_v: float = 0.1      # delta_d of eq. (9): our bound on |d - d_n| (paper leaves it open)
    ks_max: float = 40.0        # V/(m/s), ours: the cap on k_s' (see ``ks_prime``)


def h_bound(theta_range_norm: float, phi_norm: float, delta_d_v: float) -> float:
    """h = ||theta_M|| ||phi_d|| + delta_d, the smallest h allowed after eq. (25)."""
    return theta_range_norm * phi_norm + delta_d_v


def ks_prime(p_mps: float, h: float, g: RobustGains) -> float:
    """k_s' = max{k_p1 + h^2/(4 eps'), k_p2 + c (|p| - p0)^2}, c = 0 while |p| <= p0 (eq. 38),
    capped at ``ks_max``.

    The cap is ours: a drive computes u from the position of an earlier SYNC, one cycle
    before in the synchronous semantics and two when an answer came late
    (``protocol.can.cyclic``, ``loop.axis.MAX_DELAY_CYCLES``). For the sampled loop of the
    paper's stage (M = 0.06, k1 = 400, T_s = 0.4 ms) the spectral radius at k_s' = 40 is 0.84
    with one cycle of delay and 0.96 with two; at 60 it is 0.88 and 1.02 (unstable), and the
    loop is stable only up to 96 and 54 respectively (255 without delay). The quadratic branch
    passes 40 at |p| = 0.027 m/s, after a loop pause for instance, and without the cap would
    make its own error grow (seen on this machine: 3.5 mm excursions, u at its limit).
    ``tests/core/test_robust_margin.py`` computes these radii."""
    excess = abs(p_mps) - g.p0_m_s
    nonlinear = g.k_p2 + (g.c * excess * excess if excess > 0.0 else 0.0)
    return min(max(g.k_p1 + h * h / (4.0 * g.epsilon), nonlinear), g.ks_max)


def norm(values: list[float]) -> float:
    return math.sqrt(sum(v * v for v in values))
