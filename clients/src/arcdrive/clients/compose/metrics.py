"""Performance indices of Sec. 5.2, computed from a run's samples.

    L2[e]   = ||e||_rms over the whole run            (average tracking)
    e_M     = max |e|                                  (transient)
    e_F     = max |e| over the last 2 s                (final accuracy)
    L2[u]   = ||u||_rms                                (control effort)
    L2[du]  = rms of u(j T) - u((j-1) T)               (chattering, N increments)
    c_u     = L2[du] / L2[u]
    e_rest  = max |e| while y_d is at rest, once it has rested for ``settle_s`` (ours)
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

FINAL_WINDOW_S = 2.0
REST_SETTLE_S = 0.2


@dataclass(frozen=True, slots=True)
class Indices:
    e_M_um: float
    e_F_um: float
    L2e_um: float
    L2u_V: float
    L2du_V: float
    c_u: float
    e_rest_um: float | None

    def as_dict(self) -> dict:
        return asdict(self)


def indices(t_s: np.ndarray, e_m: np.ndarray, u_V: np.ndarray, at_rest: np.ndarray | None = None,
            settle_s: float = REST_SETTLE_S) -> Indices:
    t, e, u = (np.asarray(a, dtype=float) for a in (t_s, e_m, u_V))
    if not (len(t) == len(e) == len(u)) or len(t) < 2:
        raise ValueError("indices need equal-length t, e, u with at least two samples")
    final = t >= t[-1] - FINAL_WINDOW_S
    du = np.diff(u)
    l2u = float(np.sqrt(np.mean(u * u)))
    l2du = float(np.sqrt(np.mean(du * du)))
    e_rest = None
    if at_rest is not None:
        mask = rest_mask(t, np.asarray(at_rest, dtype=bool), settle_s)
        e_rest = float(np.max(np.abs(e[mask])) * 1e6) if mask.any() else None
    return Indices(
        e_M_um=float(np.max(np.abs(e)) * 1e6),
        e_F_um=float(np.max(np.abs(e[final])) * 1e6),
        L2e_um=float(np.sqrt(np.mean(e * e)) * 1e6),
        L2u_V=l2u,
        L2du_V=l2du,
        c_u=l2du / l2u if l2u > 0 else float("nan"),
        e_rest_um=e_rest,
    )


def rest_mask(t_s: np.ndarray, at_rest: np.ndarray, settle_s: float) -> np.ndarray:
    """Samples where y_d has been at rest for at least ``settle_s`` without interruption."""
    mask = np.zeros_like(at_rest)
    start = None
    for i, rest in enumerate(at_rest):
        if rest:
            start = t_s[i] if start is None else start
            mask[i] = t_s[i] - start >= settle_s - 1e-9   # sample times are not exact in binary
        else:
            start = None
    return mask
