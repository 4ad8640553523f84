"""Where a residual lives: conditioned on position, velocity and direction, acceleration, time.

Each conditioning variable is cut in bins; a bin's *unexplained energy* is what its samples
hold above the floor, Σ r² − n floor² (at least 0). Along the stroke, the bins whose mean
square is more than twice the median bin's and more than twice the floor's are candidates; the
longest run of them (a one-bin gap bridged) is the region, reported as *concentrated* when it
holds at least ``CONCENTRATED`` of the unexplained energy over at most ``NARROW`` of the
stroke. Inside the region (or everywhere, when there is none):

* *moving / near reversals*: the mean square of the samples faster than ``SLOW`` × the
  99th-percentile speed against the slower ones;
* *direction*: the mean residual m₊ while moving towards +y and m₋ towards −y. A friction
  has opposite signs (m₊ > 0 > m₋: the input supplies more than the model in the direction
  of motion), "sign of the velocity", of size (m₊ − m₋)/2; a force has the same sign in both;
  one direction only when the other's is less than a third of it; no steady sign when
  neither is a third of the region's rms;
* *time*: concentrated in time when a run of at most a third of the record holds
  ``CONCENTRATED`` of the energy (after position, since a trajectory revisits a place).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

POSITION_BINS = 24
VELOCITY_BINS = 16
ACCELERATION_BINS = 16
TIME_BINS = 12
CONCENTRATED = 0.5
NARROW = 0.5
SLOW = 0.1


@dataclass(frozen=True, slots=True)
class Bins:
    """One conditioning variable: bin edges, and per bin the sample count, rms and mean."""

    variable: str
    unit: str
    edges: np.ndarray
    count: np.ndarray
    rms: np.ndarray
    mean: np.ndarray
    unexplained: np.ndarray   # Σ r² − n floor², at least 0

    def to_dict(self) -> dict[str, object]:
        return {"variable": self.variable, "unit": self.unit, "edges": self.edges.tolist(),
                "count": self.count.tolist(), "rms": self.rms.tolist(), "mean": self.mean.tolist(),
                "unexplained_share": (self.unexplained / max(self.unexplained.sum(), 1e-300)).tolist()}


@dataclass(frozen=True, slots=True)
class Where:
    bins: tuple[Bins, ...]            # position, velocity, acceleration, time
    region_m: tuple[float, float] | None
    region_share: float               # of the unexplained energy, inside the region
    motion: str                       # "while moving", "near reversals", "at all speeds"
    direction: str                    # "both directions, sign of the velocity", ...
    level: float                      # (m₊ − m₋)/2 for a friction, the mean for a force, else the rms
    time_s: tuple[float, float] | None
    sentence: str

    def to_dict(self) -> dict[str, object]:
        return {"sentence": self.sentence, "region_m": None if self.region_m is None else list(self.region_m),
                "region_share": self.region_share, "motion": self.motion, "direction": self.direction,
                "level": self.level, "time_s": None if self.time_s is None else list(self.time_s),
                "bins": {b.variable: b.to_dict() for b in self.bins}}


def binned(variable: str, unit: str, x: np.ndarray, r: np.ndarray, floor_sq: float, nbins: int,
           limits: tuple[float, float] | None = None) -> Bins:
    lo, hi = limits or (float(np.percentile(x, 0.5)), float(np.percentile(x, 99.5)))
    if not hi > lo:
        lo, hi = float(x.min()), float(x.max()) + 1e-12
    edges = np.linspace(lo, hi, nbins + 1)
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, nbins - 1)
    count = np.bincount(idx, minlength=nbins).astype(float)
    energy = np.bincount(idx, weights=r * r, minlength=nbins)
    total = np.bincount(idx, weights=r, minlength=nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        ms = np.where(count > 0, energy / count, 0.0)
        mean = np.where(count > 0, total / count, 0.0)
    return Bins(variable, unit, edges, count.astype(int), np.sqrt(ms), mean,
                np.maximum(energy - count * floor_sq, 0.0))


def _region(b: Bins, floor_sq: float) -> tuple[int, int] | None:
    """The longest run of hot bins (one-bin gaps bridged), as [first, last + 1)."""
    ms = b.rms ** 2
    filled = b.count > 0
    if not filled.any():
        return None
    hot = filled & (ms > 2.0 * np.median(ms[filled])) & (ms > 2.0 * floor_sq)
    for i in range(1, hot.size - 1):
        hot[i] |= hot[i - 1] and hot[i + 1]
    best, start = None, None
    for i, h in enumerate(np.r_[hot, False]):
        if h and start is None:
            start = i
        elif not h and start is not None:
            if best is None or b.unexplained[start:i].sum() > b.unexplained[best[0]:best[1]].sum():
                best = (start, i)
            start = None
    return best


def _time_window(b: Bins) -> tuple[int, int] | None:
    """The shortest run of at most a third of the bins holding CONCENTRATED of the energy."""
    u = b.unexplained
    total = u.sum()
    if total <= 0:
        return None
    n = u.size
    for width in range(1, n // 3 + 1):
        sums = np.convolve(u, np.ones(width), mode="valid")
        i = int(np.argmax(sums))
        if sums[i] >= CONCENTRATED * total:
            return i, i + width
    return None


def locate(y_m: np.ndarray, v_mps: np.ndarray, a_mps2: np.ndarray, t_s: np.ndarray,
           r: np.ndarray, floor_rms: float, unit: str) -> Where:
    """Where ``r`` (on the decimated samples) holds its energy above ``floor_rms``."""
    fsq = floor_rms ** 2
    pos = binned("position", "m", y_m, r, fsq, POSITION_BINS)
    vel = binned("velocity", "m/s", v_mps, r, fsq, VELOCITY_BINS)
    acc = binned("acceleration", "m/s^2", a_mps2, r, fsq, ACCELERATION_BINS)
    tim = binned("time", "s", t_s, r, fsq, TIME_BINS, (float(t_s.min()), float(t_s.max())))
    total = pos.unexplained.sum()
    region, share = None, 0.0
    run = _region(pos, fsq)
    if run is not None and total > 0:
        share = float(pos.unexplained[run[0]:run[1]].sum() / total)
        width = (run[1] - run[0]) / POSITION_BINS
        if share >= CONCENTRATED and width <= NARROW:
            region = (float(pos.edges[run[0]]), float(pos.edges[run[1]]))
    inside = np.ones(r.size, bool) if region is None else (y_m >= region[0]) & (y_m <= region[1])
    motion, direction, level = _character(v_mps[inside], r[inside], float(np.percentile(np.abs(v_mps), 99)))
    window = _time_window(tim)
    time_s = None if window is None else (float(tim.edges[window[0]]), float(tim.edges[window[1]]))
    where = (f"concentrated between {region[0] * 1e3:.4g} and {region[1] * 1e3:.4g} mm "
             f"({share:.0%} of the unexplained energy)" if region is not None
             else "spread along the stroke")
    parts = [where, motion, direction, f"{level:.2g} {unit}"]
    if time_s is not None:
        parts.append(f"mostly between {time_s[0]:.3g} and {time_s[1]:.3g} s")
    return Where((pos, vel, acc, tim), region, share, motion, direction, level, time_s, ", ".join(parts))


def _character(v: np.ndarray, r: np.ndarray, v99: float) -> tuple[str, str, float]:
    if r.size < 10:
        return "at all speeds", "no steady sign", float(np.sqrt(np.mean(r * r))) if r.size else 0.0
    slow = np.abs(v) <= SLOW * v99
    ms_fast = float(np.mean(r[~slow] ** 2)) if (~slow).any() else 0.0
    ms_slow = float(np.mean(r[slow] ** 2)) if slow.any() else 0.0
    motion = ("while moving" if ms_fast > 2.0 * ms_slow else
              f"near reversals (below {SLOW * v99 * 1e3:.3g} mm/s)" if ms_slow > 2.0 * ms_fast
              else "at all speeds")
    rms_all = float(np.sqrt(np.mean(r * r)))
    up, down = (v > SLOW * v99), (v < -SLOW * v99)
    m_up = float(r[up].mean()) if up.sum() >= 5 else 0.0
    m_down = float(r[down].mean()) if down.sum() >= 5 else 0.0
    big = max(abs(m_up), abs(m_down))
    if big < rms_all / 3.0:
        return motion, "no steady sign", rms_all
    if min(abs(m_up), abs(m_down)) < big / 3.0:
        towards = "+y" if abs(m_up) > abs(m_down) else "-y"
        return motion, f"moving towards {towards} only", m_up if towards == "+y" else m_down
    if m_up * m_down < 0:
        return motion, "both directions, sign of the velocity", 0.5 * (m_up - m_down)
    return motion, "both directions, one sign (a force)", 0.5 * (m_up + m_down)
