"""RerunSink: decoded telemetry and estimates into a rerun RecordingStream, column-wise.

A per-sample ``rr.log`` costs ~90 µs, more than a 2.5 kHz loop leaves; ``send_columns`` sends a
whole batch (or several queued batches joined) per entity in one call. The curve of the ripple
estimate over position changes only with θ̂, so it is logged at most ``curve_rate_hz``.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import rerun as rr

from arcdrive.protocol.messages import Estimates, Telemetry
from arcdrive.clients.monitor.ripple import PITCH_M, RIPPLE_NAMES, position_grid, ripple_force

TIMELINE = "loop_time"
PATHS = {
    "e": "/tracking/e", "u": "/input/u", "position": "/position/y", "ripple_at_y": "/ripple/at_y",
    "ripple_curve": "/ripple/curve", "events": "/events", "theta": "/theta/{name}",
}
_GREY = [150, 150, 150]


class RerunSink:
    """Logs to ``recording``. Call from one thread; rerun itself sends in the background."""

    def __init__(self, recording: rr.RecordingStream, pitch_m: float = PITCH_M,
                 curve_rate_hz: float = 10.0) -> None:
        self.rec, self.pitch_m = recording, pitch_m
        self._curve_period_s = 1.0 / curve_rate_hz
        self._a_r: np.ndarray | None = None  # latest Â_r, in RIPPLE_NAMES order
        self._theta_styled: set[str] = set()
        self._last_curve_t: float | None = None
        self._y_lo = self._y_hi = None
        self.samples_logged = self.batches_logged = self.estimates_logged = 0
        rec = self.rec
        rec.log(PATHS["e"], rr.SeriesLines(names="e [m]"), static=True)
        rec.log(PATHS["u"], rr.SeriesLines(names="u [V]"), static=True)
        rec.log(PATHS["position"], rr.SeriesLines(names=["y [m]", "y_d [m]"]), static=True)
        rec.log(PATHS["ripple_at_y"], rr.SeriesLines(names="Â_rᵀS_r(y) [V]"), static=True)

    def telemetry(self, batches: Sequence[Telemetry]) -> None:
        """One send_columns per entity for all ``batches`` (consecutive, in order)."""
        samples = [s for b in batches for s in b.samples]
        if not samples:
            return
        cols = np.array([(s.t_s, s.y_m, s.y_d_m, s.e_m, s.u_v) for s in samples], dtype=np.float64)
        t, y = cols[:, 0], cols[:, 1]
        time = [rr.TimeColumn(TIMELINE, duration=t)]
        send = self.rec.send_columns
        send(PATHS["e"], time, rr.Scalars.columns(scalars=cols[:, 3]))
        send(PATHS["u"], time, rr.Scalars.columns(scalars=cols[:, 4]))
        send(PATHS["position"], time, rr.Scalars.columns(scalars=cols[:, 1:3]).partition([2] * len(t)))
        if self._a_r is not None:
            send(PATHS["ripple_at_y"], time,
                 rr.Scalars.columns(scalars=ripple_force(self._a_r, y, self.pitch_m)))
        lo, hi = float(y.min()), float(y.max())
        self._y_lo = lo if self._y_lo is None else min(lo, self._y_lo)
        self._y_hi = hi if self._y_hi is None else max(hi, self._y_hi)
        self.samples_logged += len(t)
        self.batches_logged += len(batches)

    def estimates(self, items: Sequence[Estimates]) -> None:
        """θ̂ with bounds, one send_columns per parameter for all ``items``; then the curve."""
        if not items:
            return
        by_name: dict[str, tuple[list[float], list[tuple[float, float, float]]]] = {}
        units: dict[str, str] = {}
        for est in items:
            for entry in est.theta:
                times, rows = by_name.setdefault(entry.name, ([], []))
                times.append(est.t_s)
                rows.append((entry.value, entry.min, entry.max))
                units[entry.name] = entry.unit
        for name, (times, rows) in by_name.items():
            path = PATHS["theta"].format(name=name)
            if name not in self._theta_styled:
                unit = f" [{units[name]}]" if units[name] else ""
                self.rec.log(path, rr.SeriesLines(names=[f"θ̂ {name}{unit}", "min", "max"],
                                                  colors=[[230, 120, 20], _GREY, _GREY]),
                             static=True)
                self._theta_styled.add(name)
            self.rec.send_columns(path, [rr.TimeColumn(TIMELINE, duration=times)],
                                  rr.Scalars.columns(scalars=np.array(rows, dtype=np.float64))
                                  .partition([3] * len(rows)))
        last = {e.name: e.value for e in items[-1].theta}
        if all(n in last for n in RIPPLE_NAMES):
            self._a_r = np.array([last[n] for n in RIPPLE_NAMES])
            self._maybe_curve(items[-1].t_s)
        self.estimates_logged += len(items)

    def _maybe_curve(self, t_s: float) -> None:
        if self._last_curve_t is not None and t_s - self._last_curve_t < self._curve_period_s:
            return
        assert self._a_r is not None
        lo = self._y_lo if self._y_lo is not None else 0.0
        hi = self._y_hi if self._y_hi is not None else 0.0
        x = position_grid(lo, hi, self.pitch_m)
        self.rec.set_time(TIMELINE, duration=t_s)
        self.rec.log(PATHS["ripple_curve"], rr.BarChart(ripple_force(self._a_r, x, self.pitch_m),
                                                        abscissa=x))
        self._last_curve_t = t_s

    def text(self, t_s: float | None, message: str, level: str = "WARN") -> None:
        if t_s is not None:
            self.rec.set_time(TIMELINE, duration=t_s)
        self.rec.log(PATHS["events"], rr.TextLog(message, level=level))
