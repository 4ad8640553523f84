"""The design model's basis functions and the desired regressor phi_d (eqs. 5, 7, 20).

Parameter vector (law/PAPER.md item 4):
    theta = [M, B, A_f, A_r1s, A_r1c, A_r3s, A_r3c, A_r5s, A_r5c, d_n]
Desired regressor (eq. 20 with law/PAPER.md item 1, first entry is -y_d''):
    phi_d = [-y_d'', -y_d', -S_f(y_d'), -S_r(y_d)^T, 1]
so that u_a = -phi_d^T theta_hat compensates M y_d'' + B y_d' + A_f S_f + A_r^T S_r - d_n.

Law extensions (``extensions.py``: what the analyzer found, sent as data) enter as further
columns -phi_k(t, y_d, y_d') whose weight theta_k is a force the input supplies.
"""
from __future__ import annotations

import math

from arcdrive.protocol.effects import SF_SLOPE_S_PER_M
from arcdrive.protocol.messages import PAPER_THETA

PAPER_PITCH_M = 0.060          # P, Sec. 5.1
PAPER_HARMONICS = (1, 3, 5)    # eq. (33)
SF_GAIN_S_PER_M = SF_SLOPE_S_PER_M  # 1000 s/m: S_f(v) = (2/pi) atan(1000 v), Sec. 5.3; the
#                                     STRIBECK extension term uses the same S_f (protocol)


def s_f(v_mps: float) -> float:
    """Continuous friction shape S_f(v) = (2/pi) atan(1000 v) (Sec. 5.3)."""
    return (2.0 / math.pi) * math.atan(SF_GAIN_S_PER_M * v_mps)


def s_r(x_m: float, pitch_m: float = PAPER_PITCH_M, harmonics: tuple[int, ...] = PAPER_HARMONICS) -> list[float]:
    """Ripple basis S_r(x) = [sin(k w x), cos(k w x) for k in harmonics], w = 2 pi / P (eq. 5)."""
    w = 2.0 * math.pi / pitch_m
    out: list[float] = []
    for k in harmonics:
        out.append(math.sin(k * w * x_m))
        out.append(math.cos(k * w * x_m))
    return out


def phi_d(t_s: float, y_d: float, v_d: float, a_d: float, pitch_m: float,
          harmonics: tuple[int, ...]) -> list[float]:
    """The desired regressor phi_d of eq. (20), built from the desired trajectory only."""
    phi = [-a_d, -v_d, -s_f(v_d)]
    phi.extend(-s for s in s_r(y_d, pitch_m, harmonics))
    phi.append(1.0)
    return phi


def parameter_names(harmonics: tuple[int, ...] = PAPER_HARMONICS) -> list[tuple[str, str]]:
    """(name, unit) of each entry of the paper's theta, in order; the units are the protocol's
    (``PAPER_THETA``: θ_M in V*s^2/m, θ_B in V*s/m), the ripple's harmonics as configured."""
    unit = dict(PAPER_THETA)
    names = [(n, unit[n]) for n in ("M", "B", "A_f")]
    for k in harmonics:
        names += [(f"A_r{k}s", "V"), (f"A_r{k}c", "V")]
    names.append(("d_n", unit["d_n"]))
    return names
