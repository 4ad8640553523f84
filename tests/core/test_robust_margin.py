"""The cap on k_s' (law/robust.py) against the spectral radius of the sampled loop.

The loop: the paper's stage x'' = u / M under zero-order hold at T_s, and the robust term
u = -k_s' p with p = (y_k - y_{k-1}) / T_s + k1 y_k (eq. 12 about y_d = 0), acting d cycles
after its measurement (d = 1: the synchronous semantics; d = 2: an answer a cycle late, the
most ``loop.axis.MAX_DELAY_CYCLES`` acts on). The model terms of eq. (20) do not feed back
the error, so this linear loop is the one whose stability the gain decides.
"""
from __future__ import annotations

import numpy as np
import pytest

from arcdrive.service.law.dcarc import DcarcConfig
from arcdrive.service.law.robust import RobustGains, ks_prime
from arcdrive.service.loop.axis import MAX_DELAY_CYCLES

M, T = 0.06, 0.4e-3     # the paper's stage with payload, and the default period


def radius(ks: float, delay: int, k1: float = 400.0) -> float:
    # state: x, v, y_{k-1}, then the d commands in flight (oldest first, applied now)
    n = 3 + delay
    a = np.zeros((n, n))
    a[0, 0], a[0, 1], a[0, 3] = 1.0, T, T * T / (2 * M)
    a[1, 1], a[1, 3] = 1.0, T / M
    a[2, 0] = 1.0
    for i in range(delay - 1):
        a[3 + i, 4 + i] = 1.0
    a[2 + delay, 0] = -ks * (1.0 / T + k1)
    a[2 + delay, 2] = ks / T
    return float(max(abs(np.linalg.eigvals(a))))


def test_the_cap_is_stable_with_every_delay_the_loop_acts_on():
    cap = RobustGains().ks_max
    assert DcarcConfig.dcarc1().k1_per_s == 400.0      # the k1 the radii below assume
    assert MAX_DELAY_CYCLES == 2
    radii = [radius(cap, d) for d in range(1, MAX_DELAY_CYCLES + 1)]
    assert radii == pytest.approx([0.839, 0.956], abs=2e-3)   # hand: eigenvalues above
    # and the floor of eq. (38), k_p2 = 30, as well
    assert radius(RobustGains().k_p2, MAX_DELAY_CYCLES) < 0.95


def test_the_old_cap_of_60_is_unstable_with_a_late_answer():
    """Why 40: at 60 (our earlier cap, chosen for one cycle only) a two-cycle delay has a
    radius above 1; the loop then grows its own error until u saturates."""
    assert radius(60.0, 1) < 0.9 and radius(60.0, 2) > 1.0
    # and a third cycle of delay would be unstable even at 35: the axis does not act on it
    assert radius(35.0, 3) > 1.0


def test_ks_prime_never_exceeds_the_cap_even_far_off():
    g = RobustGains()
    assert ks_prime(0.5, 1.0, g) == g.ks_max
    assert ks_prime(0.025, 1.0, g) == pytest.approx(30 + 2e5 * 0.005 ** 2)   # 35, below it
