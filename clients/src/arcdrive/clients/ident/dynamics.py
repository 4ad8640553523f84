"""Effect families of the rest of the catalogue: a spring, an input delay, a parameter step.

position_spring: a force proportional to position, ``k (y - c)``. The constant ``-k c`` is not
separable from the offset; ``centre_m`` is where spring and offset together vanish
(``-d / k``), i.e. the offset is attributed to the spring's preload.

input_delay: the input acts ``delay_s`` late, ``u(t - δ) = Φ(t) θ``; the target is replaced by
the delayed (interpolated) filtered input. δ is not found by the least-squares RSS, which a
closed loop biases (on the service's lockstep recordings, DCARC1, the paper's sinusoid, the
twin's 1 µm encoder: 0.56 ms found in a record with no delay, 0.87 ms for a real 0.4 ms).
Two causes, each shown by removing it:
1. *the loop's answer to the encoder*: the 1 µm quantum n enters the columns (n̈ in ÿ, ṅ in
   ẏ) and, through the controller's velocity difference, u itself (about -k_s ṅ, so u̇ holds
   -k_s n̈): shifting u then cancels part of the noise in the mass column, a delay of about
   M / k_s. Without friction, the quantum alone gave 0.25-0.45 ms; with an exact position, 0.
   The estimate is *instrumented* by the same columns along the reference (``Design.Z``,
   exogenous, free of n; IDIM-IV in the spirit of Janot & Gautier with the reference in place
   of a simulated output), and the delay column u̇ by the derivative of the model's force
   along the reference.
2. *friction through a reversal*: the stage sticks there while u swings through ±f_c, a force
   no function of ẏ holds, and the filters spread that residual over tens of ms. Samples
   within ``REVERSAL_REACH_PERIODS / cutoff`` of a slow or reversing velocity are left out of
   the delay's estimate (without quantization this alone took 0.45 ms to 0).
δ solves the estimating equation by Gauss-Newton on the shift: regress u(t - δ) on [Φ, u̇(t - δ)]
(instrumented when the record has a reference), move δ by the coefficient of u̇, repeat
(δ kept within [0, 50 ms]; at 0 nothing is proposed). The candidate's significance and
held-out gain are judged on the same samples, away from the reversals
(``catalogue.AWAY_FROM_REVERSALS``): near them, what a shift of u lowers is cause 2.

parameter_drift: a step of the mass (column ``ÿ H(t - t0)``) or of the offset (``H(t - t0)``)
at a time t0 inside the fitting part; the correction counts every decimated sample as a
possible step time, for each of the two parameters.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from .lawterms import Term, law_column
from .candidate import Candidate, State, filtered, no_columns, scan_refine, scored
from .model import ModelSpec
from .preprocess import Prepared
from .regress import Design, unit_of
from .twindraft import TwinDraft, Value

if TYPE_CHECKING:
    from .result import AnalysisResult, Effect

DELAY_GRID = 24          # the Bonferroni count of the delay's estimate (as the former scan)
DRIFT_GRID = 60
MAX_DELAY_S = 0.05
REVERSAL_REACH_PERIODS = 3.0   # left out of the delay's estimate: this many 1/cutoff around
SLOW_FRACTION = 0.02           # a velocity below this share of the 99th-percentile speed
DELAY_STEPS = 8                # Gauss-Newton steps on the shift


def _delayed(prep: Prepared, delay_s: float) -> np.ndarray:
    """The filtered input as it acts ``delay_s`` later, decimated: the target u(t - δ)."""
    return prep.decimate(np.interp(prep.t_full - delay_s, prep.t_full, prep.u_f))


def away_from_reversals(prep: Prepared, spec: ModelSpec) -> np.ndarray:
    """Bool over the decimated samples: farther than the filters' reach from a reversal or a
    slow stretch, where friction is a force no function of ẏ holds (module docstring, 2)."""
    v = prep.v_f
    speed = np.abs(v)
    slow = speed < SLOW_FRACTION * float(np.percentile(speed[prep.kept], 99))
    slow[1:] |= np.signbit(v[1:]) != np.signbit(v[:-1])
    reach = int(np.ceil(REVERSAL_REACH_PERIODS * prep.fs_hz / spec.cutoff_hz))
    near = np.convolve(slow.astype(float), np.ones(2 * reach + 1), mode="same") > 0
    return ~near[prep.kept]


def _solve(A: np.ndarray, b: np.ndarray, Z: np.ndarray | None) -> np.ndarray:
    """Least squares of b on A, or instrumental variables (Zᵀ A x = Zᵀ b), columns scaled."""
    scale = np.linalg.norm(A, axis=0)
    scale[scale == 0] = 1.0
    As = A / scale
    if Z is None:
        x, *_ = np.linalg.lstsq(As, b, rcond=None)
    else:
        zs = np.linalg.norm(Z, axis=0)
        zs[zs == 0] = 1.0
        x, *_ = np.linalg.lstsq((Z / zs).T @ As, (Z / zs).T @ b, rcond=None)
    return x / scale


def estimate_delay(prep: Prepared, design: Design, use: np.ndarray, hi_s: float) -> float:
    """The input delay by the estimating equation of the module docstring, on the samples ``use``."""
    X = design.X[use]
    Z = None if design.Z is None else design.Z[use]
    if Z is not None:
        theta = _solve(X, prep.u[use], Z)
        force_ref = design.Z @ theta               # the model's force along the reference
        z_rate = np.gradient(force_ref, prep.t)[use]
        Z = np.column_stack([Z, z_rate])
    delay = 0.0
    for _ in range(DELAY_STEPS):
        u_full = np.interp(prep.t_full - delay, prep.t_full, prep.u_f)
        rate = prep.decimate(np.gradient(u_full, prep.t_full))[use]
        step = _solve(np.column_stack([X, rate]), prep.decimate(u_full)[use], Z)[-1]
        delay = float(np.clip(delay + step, 0.0, hi_s))
        if abs(step) < 1e-3 / prep.fs_hz:
            break
    return delay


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

    def twin(self, d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
        """The twin's cable_spring, centre 0: the stage feels -k y (the offset stays Δ)."""
        k = r.final.parameters[f"{e.label}.stiffness"]
        d.effects.append(("cable_spring", [
            Value("stiffness_v_per_m", d.force(k), d.said("k", k, f"{d.unit}/m")),
            Value("centre_m", 0.0, "the constant part is the offset (the disturbance entry)"),
        ]))


@dataclass(frozen=True, slots=True)
class InputDelay:
    """The input reaches the plant ``delay_s`` late (drive, sensor or bus latency)."""

    kind: str = "input_delay"

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        span = float(prep.t[-1] - prep.t[0])
        hi = min(MAX_DELAY_S, span / 20.0)
        use = state.fit & away_from_reversals(prep, spec)
        if use.sum() < 5 * (state.design.X.shape[1] + 1):
            return None
        delay = estimate_delay(prep, state.design, use, hi)
        if delay <= 0.0:
            return None
        cand = Candidate(self.kind, delay, (), (), no_columns(prep.n), DELAY_GRID, target=_delayed(prep, delay))
        return scored(state, cand)

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        return no_columns(prep.n), _delayed(prep, cand.value)

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        return {"delay_s": cand.value}

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """None: a delay is not a regressor column (the law would need u(t + δ))."""
        return ()

    def twin(self, d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
        """The twin's input_delay: the delay beyond the hold's half sample when the model took
        the input at its time stamp (``hold = "sample"``)."""
        found = e.params["delay_s"]
        # the twin holds each command over its sample (acting half a sample late on average); a
        # model that took the input at its time stamp measured that half sample too
        hold = 0.5 / r.prep.fs_hz if r.spec.input_hold == "sample" else 0.0
        delay = found - hold
        if delay <= 0.0:
            d.notes.append(f"input_delay: {found * 1e3:.3g} ms after the time stamp, within the zero-order "
                           "hold's own half sample; no delay added")
            return
        d.effects.append(("input_delay", [Value("delay_s", delay, f"{found * 1e3:.4g} ms fitted"
                                                + (f" less the hold's half sample {hold * 1e3:.3g} ms" if hold else "")
                                                + f"; {d.source}")]))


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

    def twin(self, d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
        """A payload_step (mass) or a disturbance step (offset), timed from the first sample."""
        p = e.params
        t = p["time_s"] - d.t0_s
        if p["parameter"] == "mass":
            d.effects.append(("payload_step", [
                Value("time_s", t, f"from the recording's first sample; {d.source}"),
                Value("mass_delta_v_per_m_s2", d.force(p["change"]), d.said("ΔM", p["change"], d.mass_unit)),
            ]))
        else:
            d.effects.append(("disturbance", [
                Value("step_v", d.force(-p["change"]), d.said("-Δd (the stage feels -d)", -p["change"], d.unit)),
                Value("step_time_s", t, f"from the recording's first sample; {d.source}"),
            ]))


FAMILIES = (PositionSpring(), InputDelay(), ParameterDrift())  # the families this module defines (catalogue.FAMILIES)
