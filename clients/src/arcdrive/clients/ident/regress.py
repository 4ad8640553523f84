"""The base regressor Φ of ``u = Φ θ`` (paper eq. (7) / eq. (20)) and the least-squares fit."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import ModelSpec
from .preprocess import Prepared


@dataclass(frozen=True, slots=True)
class Design:
    """Regressor columns on the decimated samples, with a name and a unit for each, and the
    same columns along the reference (``Z``, instruments: see ``Prepared.reference``) when the
    recording has one."""

    names: tuple[str, ...]
    units: tuple[str, ...]
    X: np.ndarray  # (n, p)
    Z: np.ndarray | None = None  # (n, p): each column of X computed along the reference

    def extend(self, names: tuple[str, ...], units: tuple[str, ...], cols: np.ndarray,
               zcols: np.ndarray | None = None) -> "Design":
        Z = None if self.Z is None or zcols is None else np.column_stack([self.Z, zcols])
        return Design(self.names + names, self.units + units, np.column_stack([self.X, cols]), Z)


def coulomb_shape(spec: ModelSpec, v_mps: np.ndarray) -> np.ndarray:
    """S_f(v): (2/π) atan(slope v) for the smooth form (paper eq. (7)), sgn(v) for the sign form."""
    if spec.coulomb == "sign":
        return np.sign(v_mps)
    return (2.0 / np.pi) * np.arctan(spec.coulomb_slope_s_per_m * v_mps)


def unit_of(spec: ModelSpec, per: str) -> str:
    """The unit of a coefficient that multiplies a regressor measured in ``per``."""
    u = spec.input_unit
    if u == "N":
        return {"m/s^2": "kg", "m/s": "N·s/m", "": "N", "m": "N/m"}.get(per, f"N/({per})")
    # the protocol's unit table spells these (V*s^2/m for θ_M, as arcdrive.protocol.units)
    return {"m/s^2": f"{u}*s^2/m", "m/s": f"{u}*s/m", "": u, "m": f"{u}/m"}.get(per, f"{u}/({per})")


def base_design(spec: ModelSpec, prep: Prepared) -> Design:
    """Mass, viscous, Coulomb, ripple harmonics (sin, cos) and offset, as ``spec`` declares;
    with a reference, the same columns along it as ``Z``."""
    names, units, X = _base_columns(spec, prep)
    Z = None if prep.reference is None else _base_columns(spec, prep.reference)[2]
    return Design(names, units, X, Z)


def _base_columns(spec: ModelSpec, prep: Prepared) -> tuple[tuple[str, ...], tuple[str, ...], np.ndarray]:
    terms: list[tuple[str, str, np.ndarray]] = []
    if spec.mass:
        terms.append(("mass", unit_of(spec, "m/s^2"), prep.a))
    if spec.viscous:
        terms.append(("viscous", unit_of(spec, "m/s"), prep.v))
    if spec.coulomb != "none":
        terms.append(("coulomb", unit_of(spec, ""), prep.decimate(prep.lowpass(coulomb_shape(spec, prep.v_f)))))
    for k in spec.ripple_harmonics:
        phase = 2.0 * np.pi * k * prep.y_raw / spec.ripple_pitch_m
        for label, fn in (("s", np.sin), ("c", np.cos)):
            terms.append((f"ripple_{k}{label}", unit_of(spec, ""), prep.decimate(prep.lowpass(fn(phase)))))
    if spec.offset:
        terms.append(("offset", unit_of(spec, ""), np.ones(prep.n)))
    names, units, cols = zip(*terms)
    return tuple(names), tuple(units), np.column_stack(cols)


def lstsq(X: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Least squares with columns scaled to unit norm first (the columns differ by decades)."""
    scale = np.linalg.norm(X, axis=0)
    scale[scale == 0] = 1.0
    theta, *_ = np.linalg.lstsq(X / scale, y, rcond=None)
    return theta / scale


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def relative_error(target: np.ndarray, residual: np.ndarray) -> float:
    """‖τ − τ̂‖ / ‖τ‖, the figure the EMPS reference quotes."""
    return float(np.linalg.norm(residual) / np.linalg.norm(target))
