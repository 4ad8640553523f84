"""Effect families of friction the base model lacks: direction-dependent terms and Stribeck.

friction_asymmetry: F_v and F_c that differ by direction of motion: the columns |v|
(``B v + δB |v|`` is ``(B ± δB) v`` for ±v) and |S_f(v)| (``F_c S_f + δF_c |S_f|`` is
``(F_c ± δF_c)`` in magnitude for ±v). With the smooth Coulomb shape |S_f(v)| is not constant
(it falls to 0 at rest and through every reversal), so it is not the offset and is always
added. With ``coulomb = "sign"`` and an offset, ``F_c+ [v>0] - F_c- [v<0]`` is
``(F_c+ + F_c-)/2 sgn(v)`` plus a constant: the asymmetry is then carried by the offset and
|sgn(v)| is left out; the reported per-direction Coulomb values attribute the offset to
friction (``F_c± = F_c ± d``); say so when you quote them.

stribeck: friction in excess of Coulomb at low speed, ``F_s' S_f(v) exp(-(v/v_s)²)``, with
the velocity scale v_s found by a log scan and a bounded minimizer.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from .candidate import Candidate, State, scan_refine, scored
from .lawterms import Term, law_column
from .model import ModelSpec
from .preprocess import Prepared
from .regress import coulomb_shape, unit_of
from .twindraft import TwinDraft, Value

if TYPE_CHECKING:
    from .result import AnalysisResult, Effect

STRIBECK_GRID = 24


@dataclass(frozen=True, slots=True)
class FrictionAsymmetry:
    """Direction-dependent viscous (and, without an offset, Coulomb) friction."""

    kind: str = "friction_asymmetry"

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        names, units = ["abs_v"], [unit_of(spec, "m/s")]
        if spec.coulomb == "smooth" or ("offset" not in state.design.names and spec.coulomb != "none"):
            names.append("abs_coulomb")
            units.append(unit_of(spec, ""))
        cand = Candidate(self.kind, float("nan"), tuple(names), tuple(units), np.zeros((prep.n, 0)), 1)
        cols, _ = self.columns_on(prep, spec, cand, state.design.names)
        return scored(state, Candidate(self.kind, float("nan"), tuple(names), tuple(units), cols, 1))

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        cols = [prep.decimate(prep.lowpass(np.abs(prep.v_f)))]
        if "abs_coulomb" in cand.names:
            cols.append(prep.decimate(prep.lowpass(np.abs(coulomb_shape(spec, prep.v_f)))))
        return np.column_stack(cols), None

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        dv = coef["abs_v"]
        out = {"viscous_asymmetry": dv}
        if "viscous" in theta:
            out |= {"viscous_positive": theta["viscous"] + dv, "viscous_negative": theta["viscous"] - dv}
        if "coulomb" in theta:
            dc = coef["abs_coulomb"] if "abs_coulomb" in coef else theta.get("offset", 0.0)
            out |= {"coulomb_asymmetry": dc, "coulomb_positive": theta["coulomb"] + dc,
                    "coulomb_negative": theta["coulomb"] - dc}
        return out

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """|v| and, with the smooth shape, |S_f(v)|, each in ±3 × its fitted weight."""
        out = [law_column(self.kind, Term.ABS_VELOCITY, 0.0, coef["abs_v"], coef["abs_v"],
                          np.abs(prep.v))]
        if "abs_coulomb" in coef and spec.coulomb == "smooth":
            out.append(law_column(self.kind, Term.ABS_COULOMB, spec.coulomb_slope_s_per_m,
                                  coef["abs_coulomb"], coef["abs_coulomb"],
                                  np.abs(coulomb_shape(spec, prep.v))))
        return tuple(out)

    def twin(self, d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
        """The twin's friction_asymmetry: δB, δf_c as fitted (with ``coulomb = "sign"`` the
        offset carries δf_c)."""
        theta = r.final.parameters
        dv = theta[f"{e.label}.abs_v"]
        values = [Value("viscous_delta_v_per_m_s", d.force(dv), d.said("δB (+ for v > 0)", dv, f"{d.unit}·s/m"))]
        dc = theta.get(f"{e.label}.abs_coulomb")
        if dc is not None:
            values.append(Value("coulomb_delta_v", d.force(dc), d.said("δf_c (+ for v > 0)", dc, d.unit)))
        d.effects.append(("friction_asymmetry", values))


@dataclass(frozen=True, slots=True)
class Stribeck:
    """Friction in excess of Coulomb at low speed, decaying over a velocity scale v_s."""

    kind: str = "stribeck"

    @staticmethod
    def shape(spec: ModelSpec, v: np.ndarray) -> np.ndarray:
        """The declared Coulomb shape; the sign form when no Coulomb term is declared."""
        return np.sign(v) if spec.coulomb == "none" else coulomb_shape(spec, v)

    def columns_on(self, prep: Prepared, spec: ModelSpec, cand: Candidate, names: tuple[str, ...]):
        col = prep.decimate(prep.lowpass(self.shape(spec, prep.v_f) * np.exp(-np.square(prep.v_f / cand.value))))
        return col[:, None], None

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        vmax = float(np.percentile(np.abs(prep.v[state.fit]), 99))
        if vmax <= 0:
            return None
        grid = np.geomspace(1e-3 * vmax, 0.3 * vmax, STRIBECK_GRID)
        unit = unit_of(spec, "")

        def build(vs: float, exact: bool) -> Candidate:
            cand = Candidate(self.kind, vs, ("excess",), (unit,), np.zeros((prep.n, 0)), grid.size)
            if exact:
                cols, _ = self.columns_on(prep, spec, cand, state.design.names)
            else:
                cols = (self.shape(spec, prep.v) * np.exp(-np.square(prep.v / vs)))[:, None]
            return replace(cand, columns=cols)

        return scan_refine(build, state, grid, log=True)

    def basis(self, cand: Candidate, coef: dict[str, float], prep: Prepared, spec: ModelSpec):
        """S_f(v) exp(-(v/v_s)²) with the law's S_f: only when the model's shape is that one."""
        if spec.coulomb != "smooth" or spec.coulomb_slope_s_per_m != 1000.0:
            return ()
        col = coulomb_shape(spec, prep.v) * np.exp(-np.square(prep.v / cand.value))
        return (law_column(self.kind, Term.STRIBECK, cand.value, coef["excess"], coef["excess"], col),)

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        out = {"velocity_scale_m_s": cand.value, "excess": coef["excess"]}
        if "coulomb" in theta:
            out["static_friction"] = theta["coulomb"] + coef["excess"]
        return out

    def twin(self, d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
        """The twin's [friction] stiction_v, stribeck_velocity_m_s and ξ = 2."""
        excess = r.final.parameters[f"{e.label}.excess"]
        fc = r.final.parameters.get("coulomb", 0.0)
        vs = e.params["velocity_scale_m_s"]
        fc_twin, fs_twin, how = _twin_friction(r, fc, excess, vs)
        d.put("friction", "coulomb_v", d.force(fc_twin), d.said(f"f_c, {how}", fc_twin, d.unit))
        d.put("friction", "stiction_v", d.force(fs_twin), d.said(f"f_s = f_c + Stribeck excess, {how}", fs_twin, d.unit))
        d.put("friction", "stribeck_velocity_m_s", vs, f"v_s, fitted; {d.source}")
        d.put("friction", "stribeck_exponent", 2.0, "ξ: the analyzer's shape exp(-(v/v_s)²)")


def _twin_friction(r: AnalysisResult, fc: float, excess: float, vs: float) -> tuple[float, float, str]:
    """(f_c, f_s) of the twin's sgn-shaped Stribeck curve f_c + (f_s − f_c) g, g = exp(−(v/v_s)²).

    With ``coulomb = "sign"`` the fitted curve is that one (f_s = f_c + excess). With the smooth
    S_f the fitted magnitude (f_c + excess g)|S_f(v)| falls to 0 at rest, which a twin with
    stiction cannot: f_c, f_s are then the least-squares match of the two curves over the
    recorded velocities where |S_f| ≥ 1/2 (below, the twin is stuck or breaking away).
    """
    if r.spec.coulomb != "smooth":
        return fc, fc + excess, "sgn(v)"
    v = np.abs(r.prep.v)
    shape = np.abs(coulomb_shape(r.spec, v))
    keep = shape >= 0.5
    if keep.sum() < 10:
        return fc, fc + excess, "as fitted"
    g = np.exp(-np.square(v[keep] / vs))
    fitted = (fc + excess * g) * shape[keep]
    (a, b), *_ = np.linalg.lstsq(np.column_stack([1.0 - g, g]), fitted, rcond=None)
    return float(a), float(b), "the fitted smooth curve matched by sgn over the recorded speeds"


FAMILIES = (FrictionAsymmetry(), Stribeck())  # the families this module defines (catalogue.FAMILIES)
