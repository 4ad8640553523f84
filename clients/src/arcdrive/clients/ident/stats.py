"""Significance of an added effect: a nested-model F-test, honest about correlated residuals
and about the search that picked the candidate.

* The residual of a fitted dynamic model is coloured, so its n samples carry fewer than n
  independent errors. With ρ the lag-1 autocorrelation of the residual *with* the candidate
  added, an AR(1) residual has the effective sample count n_eff = n (1 - ρ) / (1 + ρ); the
  F statistic is scaled by n_eff / n and its denominator degrees of freedom are n_eff - p - q.
* The candidate is the best of m scanned ones (m independent frequencies, periods, delays or
  step times, as each family counts them), so its p-value is Bonferroni corrected: p·m.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats


@dataclass(frozen=True, slots=True)
class Significance:
    f_stat: float
    p_raw: float
    p_value: float  # Bonferroni corrected over the search
    n_eff: float
    rho: float
    dof: float      # denominator degrees of freedom of the F distribution: n_eff - p - q


def lag1_autocorrelation(r: np.ndarray) -> float:
    r = r - r.mean()
    den = float(r @ r)
    return float(r[1:] @ r[:-1] / den) if den > 0 else 0.0


def nested_f_test(rss0: float, rss1: float, n: int, p: int, q: int, residual1: np.ndarray, m_search: int) -> Significance:
    """Test that ``q`` added parameters lower the RSS from ``rss0`` to ``rss1`` beyond chance."""
    rho = min(max(lag1_autocorrelation(residual1), 0.0), 0.995)
    n_eff = n * (1.0 - rho) / (1.0 + rho)
    dof = n_eff - p - q
    if dof < 1.0 or rss1 <= 0.0 or rss0 <= rss1:
        f_stat = float("inf") if rss1 <= 0.0 < rss0 else 0.0
        p_raw = 0.0 if f_stat == float("inf") else 1.0
        return Significance(f_stat, p_raw, min(1.0, p_raw * m_search), n_eff, rho, dof)
    f_stat = ((rss0 - rss1) / q) / (rss1 / (n - p - q)) * (n_eff / n)
    p_raw = float(stats.f.sf(f_stat, q, dof))
    return Significance(float(f_stat), p_raw, min(1.0, p_raw * m_search), n_eff, rho, dof)
