"""Accepted effects as law extensions: what ``arcdrive augment`` sends to a daemon.

Each family's ``basis()`` turns its accepted effect into ``BasisSpec`` columns (lawterms.py:
θ0 = the fitted weight, box ±3 × amplitude, rate normalised to the paper's ripple weights);
an effect the law cannot take (an input delay, a parameter step) is listed with the reason.
"""
from __future__ import annotations

from collections.abc import Sequence

from arcdrive.protocol.limits import EXTENSIONS_MAX
from arcdrive.protocol.messages import BasisSpec

from .catalogue import FAMILIES
from .model import ModelSpec
from .preprocess import Prepared
from .result import AnalysisResult, LawBasis
from .trace import Accepted

WHY_NOT = {"input_delay": "a delay is not a regressor column (the law would need u(t + δ))",
           "parameter_drift": "the law already adapts the mass (θ_1) and the offset (d_n)",
           "stribeck": "its shape is the law's S_f only with coulomb = \"smooth\", slope 1000 s/m"}


def law_extensions(result: AnalysisResult) -> LawBasis:
    """Every accepted effect of ``result`` as law extensions, in the order they were accepted."""
    return result.law


def law_basis(accepted: Sequence[Accepted], theta: dict[str, float], prep: Prepared,
              spec: ModelSpec) -> LawBasis:
    """The accepted effects with the final fit's ``theta`` as law extensions."""
    specs: list[BasisSpec] = []
    skipped: list[str] = []
    for acc in accepted:
        cand = acc.candidate
        coef = {nm: theta[f"{acc.label}.{nm}"] for nm in cand.names}
        made = FAMILIES[cand.kind].basis(cand, coef, prep, spec)
        if not made:
            skipped.append(f"{acc.label}: {WHY_NOT.get(cand.kind, 'not a law column')}")
        elif len(specs) + len(made) > EXTENSIONS_MAX:
            skipped.append(f"{acc.label}: more than {EXTENSIONS_MAX} law columns")
        else:
            specs.extend(made)
    return LawBasis(tuple(specs), tuple(skipped))
