"""Accepted effects as basis functions for a controller regressor (the close-loop experiment).

Each accepted effect becomes one or more ``Basis`` terms that enter the input the same way
the analyzer fitted them: ``u = Φ_base θ + Σ θ_k φ_k``. For an adaptive law (DCARC eq. (20))
append φ_k to φ_d and θ_k to θ, with the projection bounds [theta_min, theta_max].

* ``fn(y_m, v_mps, t_s) -> float`` evaluates φ_k at one point (use the desired trajectory
  y_d, ẏ_d, t, as eq. (20) does);
* where φ_k needs more than (y, v, t) -- a mass step needs ÿ_d, an input delay needs the whole
  desired trajectory -- ``fn`` is None and ``values`` holds φ_k on the ``Trajectory`` passed in
  (None if none was passed; ``needs_trajectory`` says so).

Bounds: ``±margin × amplitude`` (amplitude of a sin/cos pair, |θ| otherwise), margin 3 by
default; the input-delay term is a scale on the predicted advance, nominal 1, in [0, margin].
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .analysis import AnalysisResult
from .model import ModelSpec
from .regress import coulomb_shape


@dataclass(frozen=True, slots=True)
class Trajectory:
    """A desired trajectory sampled in time: y_d, ẏ_d, ÿ_d."""

    t_s: np.ndarray
    y_m: np.ndarray
    v_mps: np.ndarray
    a_mps2: np.ndarray


@dataclass(frozen=True, slots=True)
class Basis:
    effect: str  # the effect's label, e.g. "position_periodic_1"
    name: str  # e.g. "sin(2π y / 0.0133 m)"
    unit: str  # unit of θ_k
    fn: Callable[[float, float, float], float] | None
    values: np.ndarray | None
    theta_fit: float
    theta_min: float
    theta_max: float
    needs_trajectory: bool = False


def _sf(spec: ModelSpec, v: float) -> float:
    return float(coulomb_shape(spec, np.asarray(v)))


def _base_force(result: AnalysisResult, traj: Trajectory, shift_s: float) -> np.ndarray:
    """The fitted base model's input on the trajectory, evaluated ``shift_s`` later."""
    spec, theta = result.spec, result.final.parameters
    t = traj.t_s + shift_s
    y, v, a = (np.interp(t, traj.t_s, x) for x in (traj.y_m, traj.v_mps, traj.a_mps2))
    out = theta.get("mass", 0.0) * a + theta.get("viscous", 0.0) * v + theta.get("offset", 0.0)
    if "coulomb" in theta:
        out = out + theta["coulomb"] * coulomb_shape(spec, v)
    for k in spec.ripple_harmonics:
        w = 2 * np.pi * k / spec.ripple_pitch_m
        out = out + theta[f"ripple_{k}s"] * np.sin(w * y) + theta[f"ripple_{k}c"] * np.cos(w * y)
    return out


def effect_basis(result: AnalysisResult, trajectory: Trajectory | None = None, margin: float = 3.0) -> list[Basis]:
    """Every accepted effect of ``result`` as basis terms, in the order they were accepted."""
    spec, theta = result.spec, result.final.parameters
    out: list[Basis] = []
    for eff in result.effects:
        lab, p = eff.label, eff.params
        units = dict(zip(result.final.design.names, result.final.design.units))

        def add(name: str, col: str, fn=None, values=None, scale: float | None = None, needs=False) -> None:
            th = theta[f"{lab}.{col}"]
            bound = margin * abs(th if scale is None else scale)
            out.append(Basis(lab, name, units[f"{lab}.{col}"], fn, values, th, -bound, bound, needs))

        if eff.kind == "position_periodic":
            w = 2 * math.pi / p["period_m"]
            add(f"sin(2π y / {p['period_m']:.6g} m)", "sin", lambda y, v, t, w=w: math.sin(w * y), scale=p["amplitude"])
            add(f"cos(2π y / {p['period_m']:.6g} m)", "cos", lambda y, v, t, w=w: math.cos(w * y), scale=p["amplitude"])
        elif eff.kind == "time_periodic":
            w = 2 * math.pi * p["frequency_hz"]
            add(f"sin(2π {p['frequency_hz']:.6g} Hz t)", "sin", lambda y, v, t, w=w: math.sin(w * t), scale=p["amplitude"])
            add(f"cos(2π {p['frequency_hz']:.6g} Hz t)", "cos", lambda y, v, t, w=w: math.cos(w * t), scale=p["amplitude"])
        elif eff.kind == "position_spring":
            add("y", "stiffness", lambda y, v, t: y)
        elif eff.kind == "friction_asymmetry":
            add("|v|", "abs_v", lambda y, v, t: abs(v))
            if f"{lab}.abs_coulomb" in theta:
                add("|S_f(v)|", "abs_coulomb", lambda y, v, t: abs(_sf(spec, v)))
        elif eff.kind == "stribeck":
            vs = p["velocity_scale_mps"]
            add(f"S_f(v) exp(-(v/{vs:.3g})²)", "excess", lambda y, v, t, vs=vs: _sf(spec, v) * math.exp(-((v / vs) ** 2)))
        elif eff.kind == "parameter_drift" and p["parameter"] == "offset":
            t0 = p["time_s"]
            add(f"H(t - {t0:.4g} s)", "step", lambda y, v, t, t0=t0: 1.0 if t >= t0 else 0.0)
        elif eff.kind == "parameter_drift":
            t0 = p["time_s"]
            vals = None if trajectory is None else trajectory.a_mps2 * (trajectory.t_s >= t0)
            add(f"ÿ_d H(t - {t0:.4g} s)", "step", values=vals, needs=True)
        elif eff.kind == "input_delay":
            d = p["delay_s"]
            vals = None if trajectory is None else _base_force(result, trajectory, d) - _base_force(result, trajectory, 0.0)
            unit = spec.input_unit
            out.append(Basis(lab, f"Φ(t + {d:.3g} s)θ - Φ(t)θ", f"{unit}/{unit}", None, vals, 1.0, 0.0, margin, True))
    return out
