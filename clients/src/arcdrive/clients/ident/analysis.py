"""``analyze``: fit the base model, trace what its residual holds, add it, report both.

The base and final parameters are fitted on the whole record (as the EMPS reference does);
the ``holdout`` figures fit on the first part only and evaluate on the held-out last part.
The residual is set against its floor (``floor.py``: what a complete model would leave) and
located along the stroke, in velocity, acceleration and time (``where.py``).
"""
from __future__ import annotations

import numpy as np

from . import floor, where
from .basis import law_basis
from .catalogue import FAMILIES
from .model import ModelSpec
from .preprocess import prepare
from .recording import Recording
from .regress import base_design, relative_error, rms
from .result import AnalysisResult, Effect, Fit, LawBasis, PartErrors
from .trace import Accepted, trace

__all__ = ["AnalysisResult", "Effect", "Fit", "LawBasis", "PartErrors", "analyze", "evaluate", "evaluate_base"]


def _effects(accepted: list[Accepted], final: Fit) -> tuple[Effect, ...]:
    theta = final.parameters
    out = []
    for acc in accepted:
        cand = acc.candidate
        coef = {nm: theta[f"{acc.label}.{nm}"] for nm in cand.names}
        params = FAMILIES[cand.kind].describe(cand, coef, theta)
        params = {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in params.items()}
        sig = acc.significance
        out.append(Effect(cand.kind, acc.label, params, float(acc.explained_fraction), float(sig.p_value),
                          float(sig.f_stat), float(sig.n_eff), float(acc.holdout_gain),
                          tuple(f"{acc.label}.{nm}" for nm in cand.names)))
    return tuple(out)


def analyze(rec: Recording, spec: ModelSpec | None = None) -> AnalysisResult:
    """Fit, trace, add, refit. Pure: numbers in, numbers out."""
    spec = spec or ModelSpec()
    prep = prepare(rec, spec)
    design = base_design(spec, prep)
    base = Fit.of(design, prep.u)
    accepted, rejected, state = trace(prep, spec, design)
    final = Fit.of(state.design, state.target)
    theta = final.parameters
    fl = floor.estimate(prep, spec, theta, final.residual, rec.input * spec.input_gain)
    unit = spec.input_unit
    return AnalysisResult(spec, prep, base, final, _effects(accepted, final), tuple(accepted), tuple(rejected),
                          PartErrors.of(design.X, prep.u, prep.fit),
                          PartErrors.of(state.design.X, state.target, prep.fit), fl,
                          where.locate(prep.y, prep.v, prep.a, prep.t, base.residual, fl.rms, unit),
                          where.locate(prep.y, prep.v, prep.a, prep.t, final.residual, fl.rms, unit),
                          law_basis(accepted, theta, prep, spec))


def evaluate_base(result: AnalysisResult, rec: Recording) -> float:
    """Relative error of the base model fitted in ``result`` on another recording (a validation run)."""
    return evaluate(result, rec)["base_relative_error"]


def evaluate(result: AnalysisResult, rec: Recording) -> dict[str, float]:
    """Both fitted models of ``result``, parameters frozen, on another recording (a validation
    run): relative error and rms of the base and of the final model."""
    prep = prepare(rec, result.spec)
    design = base_design(result.spec, prep)
    r_base = prep.u - design.X @ result.base.theta
    X, target = design.X, prep.u
    for acc in result.accepted:
        cols, new_target = FAMILIES[acc.candidate.kind].columns_on(prep, result.spec, acc.candidate, design.names)
        X = np.column_stack([X, cols])
        target = target if new_target is None else new_target
    r_final = target - X @ result.final.theta
    return {"base_relative_error": relative_error(prep.u, r_base), "base_residual_rms": rms(r_base),
            "final_relative_error": relative_error(target, r_final), "final_residual_rms": rms(r_final)}
