"""Effect families of friction the base model lacks: direction-dependent terms and Stribeck.

friction_asymmetry: F_v and F_c that differ by direction of motion. With an offset in the
model, ``F_c+ [v>0] - F_c- [v<0]`` is ``(F_c+ + F_c-)/2 sgn(v)`` plus a constant, so a Coulomb
asymmetry is already carried by the offset; what the base model cannot carry is the viscous
asymmetry, the column |v| (``B v + δB |v|`` is ``(B ± δB) v`` for ±v). Without an offset the
column |S_f(v)| is added too. The reported per-direction Coulomb values attribute the offset
to friction (``F_c± = F_c ± d``); say so when you quote them.

stribeck: friction in excess of Coulomb at low speed, ``F_s' S_f(v) exp(-(v/v_s)²)``, with
the velocity scale v_s found by a log scan and a bounded minimizer.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .candidate import Candidate, State, scan_refine, scored
from .model import ModelSpec
from .preprocess import Prepared
from .regress import coulomb_shape, unit_of

STRIBECK_GRID = 24


@dataclass(frozen=True, slots=True)
class FrictionAsymmetry:
    """Direction-dependent viscous (and, without an offset, Coulomb) friction."""

    kind: str = "friction_asymmetry"

    def search(self, prep: Prepared, spec: ModelSpec, state: State) -> Candidate | None:
        names, units = ["abs_v"], [unit_of(spec, "m/s")]
        if "offset" not in state.design.names and spec.coulomb != "none":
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
            dc = theta.get("offset", coef.get("abs_coulomb", 0.0))
            out |= {"coulomb_positive": theta["coulomb"] + dc, "coulomb_negative": theta["coulomb"] - dc}
        return out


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

    def describe(self, cand: Candidate, coef: dict[str, float], theta: dict[str, float]) -> dict[str, float]:
        out = {"velocity_scale_mps": cand.value, "excess": coef["excess"]}
        if "coulomb" in theta:
            out["static_friction"] = theta["coulomb"] + coef["excess"]
        return out
