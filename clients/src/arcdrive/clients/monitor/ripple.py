"""The ripple-force model of Xu & Yao 2000 (eq. 3 / NOTES 4), evaluated with θ̂. Sans-IO."""
from __future__ import annotations

import math

import numpy as np

PITCH_M = 0.06  # P, the magnet pitch of the paper's motor
HARMONICS = (1, 3, 5)
# names of Â_r in θ (PAPER_THETA), in the order of S_r's rows
RIPPLE_NAMES = ("A_r1s", "A_r1c", "A_r3s", "A_r3c", "A_r5s", "A_r5c")


def ripple_regressor(x_m: np.ndarray, pitch_m: float = PITCH_M) -> np.ndarray:
    """S_r(x) as an (n, 6) array: [sin ωx, cos ωx, sin 3ωx, cos 3ωx, sin 5ωx, cos 5ωx]."""
    wx = (2.0 * math.pi / pitch_m) * np.asarray(x_m, dtype=np.float64)
    cols = []
    for k in HARMONICS:
        cols += [np.sin(k * wx), np.cos(k * wx)]
    return np.stack(cols, axis=-1)


def ripple_force(a_r: np.ndarray, x_m: np.ndarray, pitch_m: float = PITCH_M) -> np.ndarray:
    """Â_rᵀ S_r(x) at each x, in the unit of Â_r (V)."""
    return ripple_regressor(x_m, pitch_m) @ np.asarray(a_r, dtype=np.float64)


def position_grid(lo_m: float, hi_m: float, pitch_m: float = PITCH_M, points: int = 241) -> np.ndarray:
    """At least one pitch wide, centred on the visited range [lo, hi]."""
    centre, half = 0.5 * (lo_m + hi_m), max(0.5 * (hi_m - lo_m), 0.5 * pitch_m)
    return np.linspace(centre - half, centre + half, points)
