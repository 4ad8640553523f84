"""What every effect family shares: the current model state, a candidate, and its score.

A candidate adds columns to the regressor (or, for a delay, replaces the target). Its score is
the drop in the residual sum of squares on the fitting part, computed by projecting the
candidate's columns out of the current design (so a candidate is judged only by what the
model cannot already explain).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import optimize

from .preprocess import Prepared
from .regress import Design


@dataclass(frozen=True, slots=True)
class State:
    """The current model: design, target (the input, or the delayed input), and fit-part algebra."""

    design: Design
    target: np.ndarray
    fit: np.ndarray
    Q: np.ndarray = field(repr=False)  # orthonormal basis of the design on the fitting part
    residual: np.ndarray = field(repr=False)  # fit-part residual
    rss: float = 0.0

    @classmethod
    def make(cls, design: Design, target: np.ndarray, fit: np.ndarray) -> "State":
        Xf = design.X[fit]
        scale = np.linalg.norm(Xf, axis=0)
        scale[scale == 0] = 1.0
        Q, _ = np.linalg.qr(Xf / scale)
        yf = target[fit]
        r = yf - Q @ (Q.T @ yf)
        return cls(design, target, fit, Q, r, float(r @ r))


@dataclass(frozen=True, slots=True)
class Candidate:
    """One effect instance: its kind, nonlinear parameter, and regressor columns on all samples."""

    kind: str
    value: float  # the nonlinear parameter (period_m, frequency_hz, velocity scale, delay_s, time_s); nan if none
    names: tuple[str, ...]
    units: tuple[str, ...]
    columns: np.ndarray  # (n, q); q may be 0 for a pure target change
    m_search: int  # number of distinct candidates the search looked at (for the Bonferroni correction)
    variant: str = ""
    target: np.ndarray | None = None  # replaces the target (input_delay)
    rss: float = float("nan")  # fit-part RSS with this candidate added
    grid: tuple[float, ...] = ()  # positions its columns are built on (friction_map's knots)

    @property
    def q(self) -> int:
        """Number of parameters the candidate adds (the nonlinear one counts)."""
        return self.columns.shape[1] + (0 if np.isnan(self.value) else 1)


def residual_with(state: State, columns: np.ndarray, target: np.ndarray | None = None) -> np.ndarray:
    """Fit-part residual after adding ``columns`` (and replacing the target, if given)."""
    r = state.residual
    if target is not None:
        yf = target[state.fit]
        r = yf - state.Q @ (state.Q.T @ yf)
    if columns.shape[1] == 0:
        return r
    C = columns[state.fit]
    Cp = C - state.Q @ (state.Q.T @ C)
    norms = np.linalg.norm(Cp, axis=0)
    keep = norms > 1e-9 * np.maximum(np.linalg.norm(C, axis=0), 1e-300)
    if not np.any(keep):
        return r
    Qc, _ = np.linalg.qr(Cp[:, keep] / norms[keep])
    return r - Qc @ (Qc.T @ r)


def rss_with(state: State, columns: np.ndarray, target: np.ndarray | None = None) -> float:
    """Fit-part RSS after adding ``columns`` (and replacing the target, if given)."""
    r = residual_with(state, columns, target)
    return float(r @ r)


def scored(state: State, cand: Candidate) -> Candidate:
    """The candidate with its fit-part RSS filled in."""
    return replace(cand, rss=rss_with(state, cand.columns, cand.target))


def scan_refine(
    build: Callable[[float, bool], Candidate],
    state: State,
    grid: np.ndarray,
    log: bool = False,
) -> Candidate:
    """Score ``build(x, exact=False)`` on ``grid``, refine the best, and return it built exactly.

    The refinement runs ``minimize_scalar`` (bounded) between the best point's two neighbours
    (in log x when ``log``), so a nonlinear parameter comes out much finer than the grid. The
    scan uses the cheap form of the columns (evaluated on the decimated samples); the returned
    candidate uses the exact form (evaluated at the full rate and filtered like the input).
    """
    rss = np.array([rss_with(state, *_cols_target(build(float(x), False))) for x in grid])
    i = int(np.argmin(rss))
    x_best, rss_best = float(grid[i]), float(rss[i])
    if grid.size >= 2:
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        fwd, inv = (np.log, np.exp) if log else ((lambda x: x), (lambda x: x))
        a, b = float(fwd(lo)), float(fwd(hi))
        res = optimize.minimize_scalar(
            lambda s: rss_with(state, *_cols_target(build(float(inv(s)), False))),
            bounds=(a, b),
            method="bounded",
            options={"xatol": 1e-5 * abs(b - a) + 1e-12, "maxiter": 40},
        )
        if res.fun < rss_best:
            x_best = float(inv(res.x))
    return scored(state, build(x_best, True))


def _cols_target(c: Candidate) -> tuple[np.ndarray, np.ndarray | None]:
    return c.columns, c.target


def no_columns(n: int) -> np.ndarray:
    return np.zeros((n, 0))


def filtered(prep: Prepared, x_full: np.ndarray) -> np.ndarray:
    """A position- or time-only column: Butterworth like the input, then decimated."""
    return prep.decimate(prep.lowpass(x_full))
