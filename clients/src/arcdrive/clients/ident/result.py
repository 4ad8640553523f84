"""What ``analyze`` returns: the fits, the effects, the floor and where the residual lives.

A leaf of the package: the families, the tracer and the law extensions read it, and it reads
none of them (``law`` is filled by ``analysis.analyze`` from ``basis.law_extensions``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from arcdrive.protocol.extensions_toml import to_dicts
from arcdrive.protocol.messages import BasisSpec

from .floor import Floor
from .model import ModelSpec
from .preprocess import Prepared
from .regress import Design, lstsq, relative_error, rms
from .spectrum import Spectrum, position_spectrum, time_spectrum
from .where import Where

if TYPE_CHECKING:                      # the tracer's records; the tracer imports the families
    from .trace import Accepted, Rejected


@dataclass(frozen=True, slots=True)
class LawBasis:
    specs: tuple[BasisSpec, ...]
    skipped: tuple[str, ...]          # "<label>: why it is not a law column"


@dataclass(frozen=True, slots=True)
class Fit:
    """A least-squares fit on the whole record and its residual."""

    design: Design
    target: np.ndarray
    theta: np.ndarray
    residual: np.ndarray

    @classmethod
    def of(cls, design: Design, target: np.ndarray) -> "Fit":
        theta = lstsq(design.X, target)
        return cls(design, target, theta, target - design.X @ theta)

    @property
    def parameters(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.design.names, self.theta)}

    @property
    def residual_rms(self) -> float:
        return rms(self.residual)

    @property
    def relative_error(self) -> float:
        return relative_error(self.target, self.residual)


@dataclass(frozen=True, slots=True)
class PartErrors:
    """Fitted on the fitting part; rms and relative error on both parts."""

    fit_rms: float
    fit_relative_error: float
    holdout_rms: float
    holdout_relative_error: float

    @classmethod
    def of(cls, X: np.ndarray, target: np.ndarray, fit: np.ndarray) -> "PartErrors":
        theta = lstsq(X[fit], target[fit])
        r = target - X @ theta
        return cls(rms(r[fit]), relative_error(target[fit], r[fit]), rms(r[~fit]), relative_error(target[~fit], r[~fit]))


@dataclass(frozen=True, slots=True)
class Effect:
    """An accepted effect as reported: kind, physical parameters, explained share, p-value."""

    kind: str
    label: str
    params: dict[str, Any]
    explained_fraction: float
    p_value: float
    f_stat: float
    n_eff: float
    holdout_gain: float
    columns: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class AnalysisResult:
    spec: ModelSpec
    prep: Prepared
    base: Fit
    final: Fit
    effects: tuple[Effect, ...]
    accepted: tuple[Accepted, ...]
    rejected: tuple[Rejected, ...]
    base_parts: PartErrors
    final_parts: PartErrors
    floor: Floor
    where_base: Where
    where_final: Where
    law: LawBasis

    @property
    def complete(self) -> bool:
        """True when the final residual is at its floor: no unmodelled effect is left to find."""
        return self.floor.near(self.final.residual_rms)

    def spectra(self, which: str = "base") -> tuple[Spectrum, Spectrum]:
        """Residual spectra (position, time) of the base or the final fit, on the whole record."""
        fit = self.base if which == "base" else self.final
        return (position_spectrum(self.prep.y, fit.residual), time_spectrum(fit.residual, self.prep.fs_decimated_hz))

    def to_dict(self) -> dict[str, Any]:
        """The ``--json`` document; ``law_extensions`` is what ``arcdrive augment`` sends."""
        pos, tim = self.spectra("base")
        law = self.law
        return {
            "model": self.spec.name,
            "data": {"samples": int(self.prep.t_full.size), "sample_rate_hz": self.prep.fs_hz,
                     "decimation": self.prep.decimation, "samples_used": self.prep.n,
                     "fit_samples": int(self.prep.fit.sum()), "holdout_fraction": self.spec.holdout_fraction,
                     "rest_left_out_s": self.prep.rest_s, "skipped_cycles_filled": self.prep.filled,
                     "notes": list(self.prep.notes)},
            "base": {"parameters": self.base.parameters, "units": dict(zip(self.base.design.names, self.base.design.units)),
                     "residual_rms": self.base.residual_rms, "relative_error": self.base.relative_error},
            "effects": [{"kind": e.kind, "params": e.params, "explained_fraction": e.explained_fraction,
                         "p_value": e.p_value, "f_stat": e.f_stat, "n_eff": e.n_eff, "holdout_gain": e.holdout_gain}
                        for e in self.effects],
            "final": {"parameters": self.final.parameters, "residual_rms": self.final.residual_rms,
                      "relative_error": self.final.relative_error},
            "floor": self.floor.to_dict(self.final.residual_rms)
            | {"base_ratio": self.floor.ratio(self.base.residual_rms), "complete": self.complete},
            "where": {"base": self.where_base.to_dict(), "final": self.where_final.to_dict()},
            "holdout": {"base_residual_rms": self.base_parts.holdout_rms, "final_residual_rms": self.final_parts.holdout_rms,
                        "base_relative_error": self.base_parts.holdout_relative_error,
                        "final_relative_error": self.final_parts.holdout_relative_error,
                        "base_fit_residual_rms": self.base_parts.fit_rms, "final_fit_residual_rms": self.final_parts.fit_rms,
                        "base_fit_relative_error": self.base_parts.fit_relative_error,
                        "final_fit_relative_error": self.final_parts.fit_relative_error},
            "base_residual_peaks": {
                "position": [{"period_m": 1.0 / f, "amplitude": a} for f, a in pos.peaks(5, f_lo=1e-9)],
                "time": [{"frequency_hz": f, "amplitude": a} for f, a in tim.peaks(5, f_lo=1e-9)],
            },
            "law_extensions": to_dicts(law.specs),
            "not_law_columns": list(law.skipped),
            "rejected_last_round": [{"kind": r.kind, "value": r.value, "reason": r.reason} for r in self.rejected],
        }
