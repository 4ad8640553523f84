"""The tracer: find, without being told, which catalogued effects the residual holds.

Greedy forward selection. Each round every family proposes its best candidate against the
current model; candidates are tried largest RSS drop first, and the first one that is

1. significant: nested F-test p-value (AR(1) effective sample count, Bonferroni over the
   family's search) below ``spec.alpha``, and
2. useful out of sample: fitted on the fitting part, it lowers the residual rms on the
   held-out part (the last ``holdout_fraction`` of the record) by ``min_holdout_gain``,

is accepted and its columns join the model. The families of ``catalogue.AWAY_FROM_REVERSALS``
are judged on the samples away from the reversals alone (``dynamics.away_from_reversals``):
both tests refit the current model and the candidate there, since near a reversal the
residual holds friction that they copy. The families of ``catalogue.LAST`` (the friction
map) are tried in a round only when no other family qualifies in it. The search stops when no
candidate qualifies or after ``max_effects``. On data that hold only the base model and noise,
nothing qualifies.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .candidate import Candidate, State, residual_with
from .catalogue import AWAY_FROM_REVERSALS, FAMILIES, LAST, ONCE
from .dynamics import away_from_reversals
from .model import ModelSpec
from .preprocess import Prepared
from .regress import Design, lstsq, rms
from .stats import Significance, nested_f_test


@dataclass(frozen=True, slots=True)
class Accepted:
    """An accepted effect: its candidate, how much it explained, and how sure we are."""

    label: str  # column prefix in the final design, e.g. "position_periodic_1"
    candidate: Candidate
    explained_fraction: float  # its RSS drop over the base model's fit-part RSS
    significance: Significance
    holdout_gain: float  # fractional drop of the held-out rms it brought


@dataclass(frozen=True, slots=True)
class Rejected:
    kind: str
    value: float
    reason: str


def holdout_rms(X: np.ndarray, target: np.ndarray, fit: np.ndarray, held: np.ndarray | None = None) -> float:
    """Fit on the fitting part, report the rms residual on the held-out part (``held``, by
    default every sample outside ``fit``)."""
    theta = lstsq(X[fit], target[fit])
    held = ~fit if held is None else held
    return rms(target[held] - X[held] @ theta)


def trace(prep: Prepared, spec: ModelSpec, base: Design) -> tuple[list[Accepted], list[Rejected], State]:
    """Run the greedy search; returns the accepted effects, the last round's rejects, the final state."""
    state = State.make(base, prep.u, prep.fit)
    rss_base = state.rss
    away = away_from_reversals(prep, spec)
    accepted: list[Accepted] = []
    rejected: list[Rejected] = []
    for _ in range(spec.max_effects):
        used = {a.candidate.kind for a in accepted}
        kinds = [k for k in spec.search if not (k in ONCE and k in used)]
        current_holdout = holdout_rms(state.design.X, state.target, prep.fit)
        rejected = []
        choice = None
        for tier in ([k for k in kinds if k not in LAST], [k for k in kinds if k in LAST]):
            if choice is None and tier:
                choice = _choose(prep, spec, state, tier, away, current_holdout, rejected)
        if choice is None:
            break
        cand, sig, gain = choice
        label = f"{cand.kind}_{sum(a.candidate.kind == cand.kind for a in accepted) + 1}"
        accepted.append(Accepted(label, cand, (state.rss - cand.rss) / rss_base, sig, gain))
        zcols = None
        if prep.reference is not None and state.design.Z is not None:
            zcols = FAMILIES[cand.kind].columns_on(prep.reference, spec, cand, state.design.names)[0]
        design = state.design.extend(tuple(f"{label}.{nm}" for nm in cand.names), cand.units, cand.columns,
                                     zcols)
        state = State.make(design, state.target if cand.target is None else cand.target, prep.fit)
    return accepted, rejected, state


def _choose(prep: Prepared, spec: ModelSpec, state: State, kinds: list[str], away: np.ndarray,
            current_holdout: float, rejected: list[Rejected]) -> tuple[Candidate, Significance, float] | None:
    """The first of the families' proposals, largest RSS drop first, that passes both tests;
    the others are appended to ``rejected``."""
    proposals = [c for k in kinds if (c := FAMILIES[k].search(prep, spec, state)) is not None]
    proposals.sort(key=lambda c: c.rss)
    for cand in proposals:
        if not cand.rss < state.rss:
            rejected.append(Rejected(cand.kind, cand.value, "explains nothing new"))
            continue
        here, rss1, fit, held, holdout = state, cand.rss, prep.fit, ~prep.fit, current_holdout
        if cand.kind in AWAY_FROM_REVERSALS:
            fit, held = prep.fit & away, ~prep.fit & away
            if not held.any():
                rejected.append(Rejected(cand.kind, cand.value, "no held-out sample where it is judged"))
                continue
            here = State.make(state.design, state.target, fit)
            holdout = holdout_rms(state.design.X, state.target, fit, held)
        r1 = residual_with(here, cand.columns, cand.target)
        if cand.kind in AWAY_FROM_REVERSALS:
            rss1 = float(r1 @ r1)
        sig = nested_f_test(here.rss, rss1, int(fit.sum()), state.design.X.shape[1], cand.q, r1, cand.m_search)
        if sig.p_value > spec.alpha:
            rejected.append(Rejected(cand.kind, cand.value, f"not significant (p = {sig.p_value:.3g})"))
            continue
        target = state.target if cand.target is None else cand.target
        X = np.column_stack([state.design.X, cand.columns])
        gain = 1.0 - holdout_rms(X, target, fit, held) / holdout
        if gain < spec.min_holdout_gain:
            rejected.append(Rejected(cand.kind, cand.value, f"held-out rms drops only {gain:.2%}"))
            continue
        return cand, sig, gain
    return None
