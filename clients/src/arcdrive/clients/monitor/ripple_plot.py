"""The ripple curve Â_rᵀS_r(x) as a drawing: a polyline in (x mm, force mV) with its axes.

A rerun time-series view can only put a timeline on its abscissa, so the curve over position
is drawn in a 2-D view: x in mm to the right, force in mV upward (rerun's 2-D y axis points
down, so the drawing's y is −F). The axes are strips too, with tick labels as labelled points.
Sans-IO: every function returns arrays and strings.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, slots=True)
class Axes2D:
    strips: list[np.ndarray]        # polylines of the axes and tick marks, drawing coordinates
    label_xy: np.ndarray            # (n, 2) anchor of each tick label
    labels: list[str]


def nice_step(span: float, ticks: int = 4) -> float:
    """The 1-2-5 step nearest to cutting ``span`` into ``ticks`` parts."""
    raw = max(span, 1e-12) / ticks
    base = 10.0 ** math.floor(math.log10(raw))
    return min((m * base for m in (1.0, 2.0, 5.0, 10.0)), key=lambda step: abs(math.log(step / raw)))


ASPECT = 0.45  # height of the force range ±f_lim over the width of the position range


def force_scale(x_lo_mm: float, x_hi_mm: float, f_lim_mV: float) -> float:
    """Drawing units per mV, so that ±f_lim spans ``ASPECT`` of the position range."""
    return ASPECT * (x_hi_mm - x_lo_mm) / (2.0 * max(f_lim_mV, 1e-9))


def curve_points(x_m: np.ndarray, force_V: np.ndarray, scale: float) -> np.ndarray:
    """(n, 2) drawing coordinates of the curve: x in mm, −F·scale in mV drawing units."""
    return np.stack([np.asarray(x_m) * 1e3, -np.asarray(force_V) * 1e3 * scale], axis=-1)


def _fmt(v: float) -> str:
    return f"{v:+g}" if v else "0"


def axes(x_lo_mm: float, x_hi_mm: float, f_lim_mV: float, scale: float) -> Axes2D:
    """Axes for x in [x_lo, x_hi] mm and a force in ±f_lim mV, with 1-2-5 ticks."""
    f_top = f_lim_mV * scale
    tick = 0.015 * (x_hi_mm - x_lo_mm)
    strips = [np.array([[x_lo_mm, 0.0], [x_hi_mm, 0.0]]),           # x axis on F = 0
              np.array([[x_lo_mm, -f_top], [x_lo_mm, f_top]])]      # force axis at the left
    xy, labels = [], []
    step = nice_step(x_hi_mm - x_lo_mm)
    for x in np.arange(math.ceil(x_lo_mm / step) * step, x_hi_mm + 1e-9, step):
        strips.append(np.array([[x, 0.0], [x, tick]]))
        xy.append((x, 2.5 * tick))
        labels.append(f"{_fmt(round(x, 6))} mm")
    f_step = nice_step(f_lim_mV, 2)
    for f in np.arange(-math.floor(f_lim_mV / f_step) * f_step, f_lim_mV + 1e-9, f_step):
        if abs(f) < 1e-9:
            continue
        strips.append(np.array([[x_lo_mm, -f * scale], [x_lo_mm + tick, -f * scale]]))
        xy.append((x_lo_mm + 4.0 * tick, -f * scale))
        labels.append(f"{_fmt(round(f, 6))} mV")
    return Axes2D(strips, np.array(xy, dtype=np.float64).reshape(-1, 2), labels)
