"""Discontinuous projection of the discrete-time update (eq. 29, from eq. 11)."""
from __future__ import annotations


def project(theta: list[float], lo: list[float], hi: list[float]) -> list[float]:
    """theta_i clipped to [theta_i,min, theta_i,max], component by component (eq. 29)."""
    return [h if t > h else (l if t < l else t) for t, l, h in zip(theta, lo, hi)]
