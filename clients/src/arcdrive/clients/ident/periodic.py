"""Effect families periodic in position (a ripple the model lacks) or in time (a vibration).

Both are found the same way: the residual's spectrum (against a uniform position grid, or
against time) gives the strongest peaks, each peak is refined by a bounded 1-D minimizer of
the fit-part RSS, and the best becomes the candidate. The search correction counts the
independent frequencies in the scanned band: (f_max - f_min) × span, span being the travel
(or the duration) of the fitting part.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .candidate import Candidate, State, filtered, scan_refine
from .lawterms import Term, law_column
from .model import ModelSpec
from .preprocess import Prepared
from .regress import unit_of
from .spectrum import amplitude_spectrum, position_grid, top_peaks
from .twindraft import TwinDraft, Value, wrap

if TYPE_CHECKING:
    from .result import AnalysisResult, Effect

PEAKS = 3  # spectral peaks refined per family and round
MIN_PERIOD_M = 0.5e-3


def _sin_cos_filtered(prep: Prepared, cycles: np.ndarray) -> np.ndarray:
    phase = 2.0 * np.pi * cycles
    return np.column_stack([filtered(prep, np.sin(phase)), filtered(prep, np.cos(phase))])


def _sin_cos_builder(kind: str, prep: Prepared, full: np.ndarray, decimated: np.ndarray,
                     unit: str, m: int, value: Callable[[float], float]):
    """The candidate at frequency f (per metre or per second) of sin, cos of 2π f x: exact
    columns through the preprocessing filter from ``full`` x, or plain ones on ``decimated``
    x for the search; the candidate's value is ``value(f)`` (the period, or f itself)."""
    def build(f: float, exact: bool) -> Candidate:
        if exact:
            cols = _sin_cos_filtered(prep, f * full)
        else:
            phase = 2.0 * np.pi * f * decimated
            cols = np.column_stack([np.sin(phase), np.cos(phase)])
        return Candidate(kind, value(f), ("sin", "cos"), (unit, unit), cols, m)
    return build


@dataclass(frozen=True, slots=True)
class PositionPeriodic:
    """A force periodic in position, any period from 0.5 mm to half the travel."""

    kind: str = "position_periodic"

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        y = prep.y[state.fit]
        travel = float(np.ptp(y))
        min_period = max(MIN_PERIOD_M, 4.0 * travel / y.size)
        if travel < 4.0 * min_period:
            return None
        f_lo, f_hi = 2.0 / travel, 1.0 / min_period
        centres, values = position_grid(y, state.residual, min_period / 4.0)
        freq, amp = amplitude_spectrum(values, centres[1] - centres[0])
        m = max(1, int(np.ceil((f_hi - f_lo) * travel)))
        unit = unit_of(spec, "")

        build = _sin_cos_builder(self.kind, prep, prep.y_raw, prep.y, unit, m, lambda f: 1.0 / f)
        return _best_near_peaks(build, state, freq, amp, f_lo, f_hi, 0.75 / travel)

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        return _sin_cos_filtered(prep, prep.y_raw / cand.value), None

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """sin, cos of 2π y / P, each in ±3 × the amplitude."""
        return _pair(self.kind, cand.value, coef, 2.0 * np.pi * prep.y / cand.value)

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        return _described_pair("period_m", cand, coef)

    def twin(self, d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
        """The twin's position_periodic: the stage feels -(s sin + c cos) of the fit."""
        p = e.params
        _twin_pair(d, self.kind, "period_m", "P", p, math.atan2(p["cos"], p["sin"]) + math.pi,
                   "the force on the stage is -(sin·s + cos·c) of the fit")


@dataclass(frozen=True, slots=True)
class TimePeriodic:
    """A force periodic in time (a vibration, a supply hum): any frequency below the cutoff."""

    kind: str = "time_periodic"

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        t = prep.t[state.fit]
        span = float(t[-1] - t[0])
        f_lo = 2.0 / span
        f_hi = min(0.9 * spec.cutoff_hz, 0.4 * prep.fs_decimated_hz)
        if f_hi <= f_lo:
            return None
        freq, amp = amplitude_spectrum(state.residual, 1.0 / prep.fs_decimated_hz)
        m = max(1, int(np.ceil((f_hi - f_lo) * span)))
        unit = unit_of(spec, "")

        build = _sin_cos_builder(self.kind, prep, prep.t_full, prep.t, unit, m, lambda f: f)
        return _best_near_peaks(build, state, freq, amp, f_lo, f_hi, 0.75 / span)

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        return _sin_cos_filtered(prep, cand.value * prep.t_full), None

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """sin, cos of 2π f t (t the recording's loop time, which the law uses too)."""
        return _pair(self.kind, cand.value, coef, 2.0 * np.pi * cand.value * prep.t)

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        return _described_pair("frequency_hz", cand, coef)

    def twin(self, d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
        """The twin's time_periodic, its phase moved to the recording's first sample (t = 0)."""
        p = e.params
        phase = math.atan2(p["cos"], p["sin"]) + math.pi + 2.0 * math.pi * p["frequency_hz"] * d.t0_s
        _twin_pair(d, self.kind, "frequency_hz", "f", p, phase,
                   f"at the recording's first sample (t = {d.t0_s:.6g} s), the twin's t = 0")


def _pair(kind: str, parameter: float, coef: dict[str, float], phase: np.ndarray):
    amplitude = float(np.hypot(coef["sin"], coef["cos"]))
    return (law_column(kind, Term.SIN, parameter, coef["sin"], amplitude, np.sin(phase)),
            law_column(kind, Term.COS, parameter, coef["cos"], amplitude, np.cos(phase)))


def _described_pair(key: str, cand: Candidate, coef: dict[str, float]) -> dict[str, float]:
    """A sin/cos pair's parameters: its period or frequency (``key``), amplitude and phase."""
    s, c = coef["sin"], coef["cos"]
    return {key: cand.value, "amplitude": float(np.hypot(s, c)), "phase_rad": float(np.arctan2(c, s)),
            "sin": s, "cos": c}


def _twin_pair(d: TwinDraft, kind: str, key: str, symbol: str, p: dict, phase: float,
               why: str) -> None:
    """A sin/cos pair as the twin's effect of the same name: its period or frequency, the
    amplitude in the twin's unit and the phase of the force the stage feels."""
    d.effects.append((kind, [
        Value(key, p[key], f"{symbol}, fitted; {d.source}"),
        Value("amplitude_v", d.force(p["amplitude"]), d.said("amplitude", p["amplitude"], d.unit)),
        Value("phase_rad", wrap(phase), why),
    ]))


def _best_near_peaks(build, state: State, freq: np.ndarray, amp: np.ndarray, f_lo: float, f_hi: float,
                     half: float) -> Candidate | None:
    """Refine around each of the residual spectrum's top peaks (+-half a bin span); keep the best."""
    best = None
    for f0 in top_peaks(freq, amp, f_lo, f_hi, PEAKS):
        grid = np.array([max(f0 - half, f_lo), f0, min(f0 + half, f_hi)])
        cand = scan_refine(build, state, grid)
        if best is None or cand.rss < best.rss:
            best = cand
    return best


FAMILIES = (PositionPeriodic(), TimePeriodic())  # the families this module defines (catalogue.FAMILIES)
