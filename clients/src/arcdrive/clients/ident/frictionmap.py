"""The friction-map family: Coulomb and viscous friction that vary along the stroke.

f_c(y) = F_c + Σ w_i B_i(y) and B(y) = B + Σ b_i B_i(y), B_i the piecewise-linear hats of the
knots y_i (``arcdrive.protocol.effects.hat``: 1 at y_i, 0 at the neighbouring knots, held at
1 beyond the end knots, Σ B_i = 1). The columns are S_f(ẏ) B_i(y) and ẏ B_i(y), each filtered
after the nonlinearity as the input is; since Σ B_i = 1 the first knot's columns are the base
model's Coulomb and viscous columns and are left out (w_0 = b_0 = 0).

Knots from the data: at the quantiles 0, 1/2^L, …, 1 of the positions visited while moving
(``SLOW`` of the 99th-percentile speed or faster) in the fitting part, so each interval holds
as many samples. Each grid contains the coarser one, so their spans are nested: the search
starts at the coarsest grid that is significant (nested F-test, Bonferroni over the grids)
and refines while the refinement is significant at ``alpha`` and lowers the held-out rms by
``min_holdout_gain``, the rules the tracer applies to every family; then the viscous columns
are added by the same two tests. The grid's interior knots are then moved, one at a time and
``REFINE_PASSES`` times over, each to the place between its neighbours that minimises the
fitting part's RSS (free-knot least squares, ``minimize_scalar`` bounded): a band's corners
rarely fall on the quantiles, and hats with misplaced corners leave a sign-of-velocity
residual at them (the twin's 0-15-30 mm band: 2.03 × the floor on the quantiles, 1.19 moved).
The tracer's tests then judge the moved map. At most ``MAX_LEVEL``: 2^3 + 1 = 9 knots, 9 Coulomb
columns for a law (``EXTENSIONS_MAX`` is 16).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy import optimize

from arcdrive.protocol.effects import SF_SLOPE_S_PER_M

from .candidate import Candidate, State, residual_with, scored
from .lawterms import Term, law_column
from .model import ModelSpec
from .preprocess import Prepared
from .regress import coulomb_shape, lstsq, rms, unit_of
from .stats import nested_f_test
from .twindraft import TwinDraft, Value

if TYPE_CHECKING:
    from .result import AnalysisResult, Effect

MAX_LEVEL = 3
SLOW = 0.1
MIN_MOVING = 200
REFINE_PASSES = 2
KNOT_GAP = 0.1         # a moved knot keeps this fraction of its intervals from its neighbours


def hats(knots: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(n, K) B_i(y): the hats of ``knots`` (the protocol's ``hat``, vectorised)."""
    eye = np.eye(knots.size)
    return np.column_stack([np.interp(y, knots, eye[i]) for i in range(knots.size)])


def grid(prep: Prepared, fit: np.ndarray, level: int) -> np.ndarray | None:
    v99 = float(np.percentile(np.abs(prep.v[fit]), 99))
    moving = fit & (np.abs(prep.v) > SLOW * v99)
    if moving.sum() < MIN_MOVING:
        return None
    knots = np.unique(np.quantile(prep.y[moving], np.linspace(0.0, 1.0, 2 ** level + 1)))
    return knots if knots.size >= 3 else None


def _shape(spec: ModelSpec, v: np.ndarray) -> np.ndarray:
    return np.sign(v) if spec.coulomb == "none" else coulomb_shape(spec, v)


@dataclass(frozen=True, slots=True)
class FrictionMap:
    """Coulomb (and viscous) friction weighted by hats of position over the visited stroke."""

    kind: str = "friction_map"

    def _names(self, knots: np.ndarray, viscous: bool, design: tuple[str, ...]) -> tuple[str, ...]:
        first_c = 1 if "coulomb" in design else 0
        first_b = 1 if "viscous" in design else 0
        names = [f"fc_{i}" for i in range(first_c, knots.size)]
        if viscous:
            names += [f"b_{i}" for i in range(first_b, knots.size)]
        return tuple(names)

    def _columns(self, prep: Prepared, spec: ModelSpec, knots: np.ndarray, names: tuple[str, ...],
                 exact: bool) -> np.ndarray:
        if exact:
            h = hats(knots, prep.y_f)
            s = _shape(spec, prep.v_f)
        else:
            h = hats(knots, prep.y)
            s = _shape(spec, prep.v)
        cols = []
        for nm in names:
            term, i = nm.split("_")
            col = (s if term == "fc" else (prep.v_f if exact else prep.v)) * h[:, int(i)]
            if exact:
                col = prep.decimate(prep.lowpass(col) if term == "fc" else col)
            cols.append(col)
        return np.column_stack(cols) if cols else np.zeros((prep.n, 0))

    def _candidate(self, prep: Prepared, spec: ModelSpec, state: State, knots: np.ndarray,
                   viscous: bool, exact: bool, m: int) -> Candidate:
        names = self._names(knots, viscous, state.design.names)
        units = tuple(unit_of(spec, "" if nm.startswith("fc") else "m/s") for nm in names)
        cols = self._columns(prep, spec, knots, names, exact)
        return scored(state, Candidate(self.kind, float(knots.size), names, units, cols, m,
                                       grid=tuple(float(k) for k in knots)))

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        grids = [g for level in range(1, MAX_LEVEL + 1) if (g := grid(prep, state.fit, level)) is not None]
        if not grids:
            return None
        m = len(grids) + 1                      # the grids, and the viscous step
        tried = [self._candidate(prep, spec, state, g, False, False, m) for g in grids]
        n, p = int(state.fit.sum()), state.design.X.shape[1]
        pvals = [nested_f_test(state.rss, c.rss, n, p, c.q, residual_with(state, c.columns), m).p_value
                 for c in tried]
        start = next((i for i, pv in enumerate(pvals) if pv <= spec.alpha), int(np.argmin(pvals)))
        best = tried[start]
        for finer in tried[start + 1:]:
            if not self._better(state, spec, best, finer):
                break
            best = finer
        knots = np.array(best.grid)
        viscous = self._better(state, spec, best, self._candidate(prep, spec, state, knots, True, False, m))
        knots = self._refined(prep, spec, state, knots, viscous, m)
        return self._candidate(prep, spec, state, knots, viscous, True, m)

    def _refined(self, prep: Prepared, spec: ModelSpec, state: State, knots: np.ndarray,
                 viscous: bool, m: int) -> np.ndarray:
        """The interior knots moved to lower the fitting part's RSS (see the module docstring)."""
        k = knots.copy()
        for _ in range(REFINE_PASSES):
            for i in range(1, k.size - 1):
                def rss(x: float, i: int = i) -> float:
                    trial = k.copy()
                    trial[i] = x
                    return self._candidate(prep, spec, state, trial, viscous, False, m).rss
                gap = KNOT_GAP * min(k[i] - k[i - 1], k[i + 1] - k[i])
                res = optimize.minimize_scalar(rss, bounds=(k[i - 1] + gap, k[i + 1] - gap), method="bounded",
                                               options={"xatol": 1e-3 * (k[i + 1] - k[i - 1])})
                if res.fun < rss(float(k[i])):
                    k[i] = float(res.x)
        return k

    def _better(self, state: State, spec: ModelSpec, coarse: Candidate, fine: Candidate) -> bool:
        """``fine`` (whose span holds ``coarse``'s) passes the tracer's two tests against it."""
        if not fine.rss < coarse.rss:
            return False
        n, p = int(state.fit.sum()), state.design.X.shape[1] + coarse.columns.shape[1]
        sig = nested_f_test(coarse.rss, fine.rss, n, p, fine.columns.shape[1] - coarse.columns.shape[1],
                            residual_with(state, fine.columns), 1)
        if sig.p_value > spec.alpha:
            return False
        before = _holdout(np.column_stack([state.design.X, coarse.columns]), state.target, state.fit)
        after = _holdout(np.column_stack([state.design.X, fine.columns]), state.target, state.fit)
        return 1.0 - after / before >= spec.min_holdout_gain

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        return self._columns(prep, spec, np.array(cand.grid), cand.names, True), None

    @staticmethod
    def levels(cand: Candidate, coef: dict[str, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(knots, w, b): the map's Coulomb and viscous weights at every knot (0 where left out)."""
        knots = np.array(cand.grid)
        w = np.array([coef.get(f"fc_{i}", 0.0) for i in range(knots.size)])
        b = np.array([coef.get(f"b_{i}", 0.0) for i in range(knots.size)])
        return knots, w, b

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, object]:
        knots, w, b = self.levels(cand, coef)
        fc = theta.get("coulomb", 0.0) + w
        visc = theta.get("viscous", 0.0) + b
        excess = fc - np.median(fc)
        i = int(np.argmax(np.abs(excess)))
        out: dict[str, object] = {"knots": int(knots.size), "peak_m": float(knots[i]),
                                  "peak_excess": float(excess[i])}
        over = np.abs(excess) >= 0.5 * abs(excess[i])
        lo, hi = i, i
        while lo > 0 and over[lo - 1]:
            lo -= 1
        while hi < knots.size - 1 and over[hi + 1]:
            hi += 1
        out |= {"band_from_m": float(knots[lo]), "band_to_m": float(knots[hi]),
                "knots_m": knots.tolist(), "coulomb_at_knots": fc.tolist()}
        if any(nm.startswith("b_") for nm in cand.names):
            out["viscous_at_knots"] = visc.tolist()
        return out

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """A Coulomb map column at every knot (with the law's S_f only), and a viscous one where
        the map has them; θ0 the weights less their mean (the law's own Coulomb and viscous
        carry the mean), box ±3 × the largest."""
        knots, w, b = self.levels(cand, coef)
        h = hats(knots, prep.y)
        out = []
        if spec.coulomb == "smooth" and spec.coulomb_slope_s_per_m == SF_SLOPE_S_PER_M:
            s = coulomb_shape(spec, prep.v)
            dev = w - w.mean()
            scale = float(np.max(np.abs(dev)))
            out += [law_column(self.kind, Term.COULOMB_MAP, float(k), float(d), scale, s * h[:, i])
                    for i, (k, d) in enumerate(zip(knots, dev))]
        if any(nm.startswith("b_") for nm in cand.names):
            dev = b - b.mean()
            scale = float(np.max(np.abs(dev)))
            out += [law_column(self.kind, Term.VISCOUS_MAP, float(k), float(d), scale, prep.v * h[:, i])
                    for i, (k, d) in enumerate(zip(knots, dev))]
        return tuple(out)

    def twin(self, d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
        """The twin's friction_map: w_i and b_i at the knots (the base f_c and B are the first
        knot's, as fitted)."""
        acc = next(a for a in r.accepted if a.label == e.label)
        coef = {nm: r.final.parameters[f"{e.label}.{nm}"] for nm in acc.candidate.names}
        knots, w, b = self.levels(acc.candidate, coef)
        d.effects.append(("friction_map", [
            Value("knots_m", tuple(knots.tolist()), f"the map's knots, from the data; {d.source}"),
            Value("coulomb_v", tuple(d.force(x) for x in w),
                  "δf_c at each knot, the first 0; " + d.said("the largest", float(w[np.argmax(np.abs(w))]), d.unit)),
            Value("viscous_v_per_m_s", tuple(d.force(x) for x in b),
                  "δB at each knot, the first 0 (all 0: the map's viscous part was not significant)"
                  if not np.any(b) else "δB at each knot, the first 0; "
                  + d.said("the largest", float(b[np.argmax(np.abs(b))]), f"{d.unit}·s/m")),
        ]))


def _holdout(X: np.ndarray, target: np.ndarray, fit: np.ndarray) -> float:
    theta = lstsq(X[fit], target[fit])
    return rms(target[~fit] - X[~fit] @ theta)


FAMILIES = (FrictionMap(),)  # the families this module defines (catalogue.FAMILIES)
