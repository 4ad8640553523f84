"""Effect families of the rest of the catalogue: a spring, an input delay, a parameter step.

position_spring: a force proportional to position, ``k (y - c)``. The constant ``-k c`` is not
separable from the offset; ``centre_m`` is where spring and offset together vanish
(``-d / k``), i.e. the offset is attributed to the spring's preload.

input_delay: the input acts ``delay_s`` late, ``u(t - δ) = Φ(t) θ``; the target is replaced by
the delayed (interpolated) filtered input. Searched from a quarter sample to 50 ms on a log grid.

parameter_drift: a step of the mass (column ``ÿ H(t - t0)``) or of the offset (``H(t - t0)``)
at a time t0 inside the fitting part; the correction counts every decimated sample as a
possible step time, for each of the two parameters.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .lawterms import Term, law_column
from .candidate import Candidate, State, filtered, no_columns, scan_refine, scored
from .model import ModelSpec
from .preprocess import Prepared
from .regress import unit_of

DELAY_GRID = 24
DRIFT_GRID = 60
MAX_DELAY_S = 0.05


def _delayed(prep: Prepared, delay_s: float) -> np.ndarray:
    """The filtered input as it acts ``delay_s`` later, decimated: the target u(t - δ)."""
    return prep.decimate(np.interp(prep.t_full - delay_s, prep.t_full, prep.u_f))


@dataclass(frozen=True, slots=True)
class PositionSpring:
    """A force proportional to position (a cable, a spring, a flexure)."""

    kind: str = "position_spring"

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        names, units = ["stiffness"], [unit_of(spec, "m")]
        if "offset" not in state.design.names:
            names.append("preload")
            units.append(unit_of(spec, ""))
        cand = Candidate(self.kind, float("nan"), tuple(names), tuple(units), np.zeros((prep.n, 0)), 1)
        return scored(state, replace(cand, columns=self.columns_on(prep, spec, cand, state.design.names)[0]))

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        cols = [filtered(prep, prep.y_raw)] + ([np.ones(prep.n)] if "preload" in cand.names else [])
        return np.column_stack(cols), None

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        k = coef["stiffness"]
        d = theta.get("offset", coef.get("preload", 0.0))
        return {"stiffness_per_m": k, "centre_m": -d / k if k else float("nan")}

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """y, in ±3 × the fitted stiffness (the preload stays with the offset, d_n)."""
        return (law_column(self.kind, Term.POSITION, 0.0, coef["stiffness"], coef["stiffness"],
                           prep.y),)


@dataclass(frozen=True, slots=True)
class InputDelay:
    """The input reaches the plant ``delay_s`` late (drive, sensor or bus latency)."""

    kind: str = "input_delay"

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        span = float(prep.t[-1] - prep.t[0])
        hi = min(MAX_DELAY_S, span / 20.0)
        lo = 0.25 / prep.fs_hz
        if hi <= lo:
            return None
        grid = np.geomspace(lo, hi, DELAY_GRID)

        def build(delay: float, exact: bool) -> Candidate:
            if exact:
                target = _delayed(prep, delay)
            else:
                target = np.interp(prep.t - delay, prep.t, prep.u)
            return Candidate(self.kind, delay, (), (), no_columns(prep.n), grid.size, target=target)

        return scan_refine(build, state, grid, log=True)

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        return no_columns(prep.n), _delayed(prep, cand.value)

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        return {"delay_s": cand.value}

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """None: a delay is not a regressor column (the law would need u(t + δ))."""
        return ()


@dataclass(frozen=True, slots=True)
class ParameterDrift:
    """A step change of the mass or of the offset at some time (a payload, a thermal jump)."""

    kind: str = "parameter_drift"

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        t_fit = prep.t[state.fit]
        lo = t_fit[0] + 0.05 * (t_fit[-1] - t_fit[0])
        hi = t_fit[-1] - 0.05 * (t_fit[-1] - t_fit[0])
        grid = np.linspace(lo, hi, DRIFT_GRID)
        variants = [v for v in ("mass", "offset") if v in state.design.names]
        m = max(1, len(variants) * int(np.sum((t_fit >= lo) & (t_fit <= hi))))
        best = None
        for variant in variants:
            base = prep.a if variant == "mass" else np.ones(prep.n)
            unit = state.design.units[state.design.names.index(variant)]

            def build(t0: float, exact: bool, base=base, variant=variant, unit=unit) -> Candidate:
                col = base * (prep.t >= t0)
                return Candidate(self.kind, t0, ("step",), (unit,), col[:, None], m, variant=variant)

            cand = scan_refine(build, state, grid)
            if best is None or cand.rss < best.rss:
                best = cand
        return best

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        base = prep.a if cand.variant == "mass" else np.ones(prep.n)
        return (base * (prep.t >= cand.value))[:, None], None

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        before = theta.get(cand.variant, 0.0)
        return {"time_s": cand.value, "parameter": cand.variant, "before": before,
                "after": before + coef["step"], "change": coef["step"]}

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """None: the law already adapts the mass (θ_1) and the offset (d_n) it would step."""
        return ()
