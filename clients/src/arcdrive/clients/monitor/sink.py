"""RerunSink: decoded telemetry and estimates into a rerun RecordingStream, column-wise.

A per-sample ``rr.log`` costs ~90 µs, more than a 2.5 kHz loop leaves; ``send_columns`` sends a
whole batch (or several queued batches joined) per entity in one call. The curve of the ripple
estimate over position changes only with θ̂, so it is logged at most ``curve_rate_hz``.

Zenoh keeps order within a key, not across keys: an Estimates can arrive before or after the
telemetry of the same instant. So Â_rᵀS_r(y) of a sample is computed once an Estimates at or
after its time has arrived, with the newest Â_r whose t_s ≤ the sample's t_s (``close()``
settles the rest with the newest one); samples older than the first Estimates get none.
"""
from __future__ import annotations

import bisect
from collections.abc import Sequence

import numpy as np
import rerun as rr

from arcdrive.protocol.messages import Estimates, Telemetry
from arcdrive.clients.monitor.ripple import (
    PITCH_M, RIPPLE_NAMES, position_grid, ripple_force, ripple_regressor,
)

TIMELINE = "loop_time"
PATHS = {
    "e": "/tracking/e", "u": "/input/u", "position": "/position/y", "ripple_at_y": "/ripple/at_y",
    "ripple_curve": "/ripple/curve", "events": "/events", "theta": "/theta/{name}",
}
_GREY = [150, 150, 150]
PENDING_MAX = 25_000  # samples (10 s at 2.5 kHz) held back at most for their Â_r


class RerunSink:
    """Logs to ``recording``. Call from one thread; rerun itself sends in the background."""

    def __init__(self, recording: rr.RecordingStream, pitch_m: float = PITCH_M,
                 curve_rate_hz: float = 10.0) -> None:
        self.rec, self.pitch_m = recording, pitch_m
        self._curve_period_s = 1.0 / curve_rate_hz
        self._a_r: np.ndarray | None = None  # newest Â_r (by t_s), in RIPPLE_NAMES order
        self._hist_t: list[float] = []  # t_s of the Â_r in _hist_a, increasing
        self._hist_a: list[np.ndarray] = []
        self._pending: list[np.ndarray] = []  # (n, 2) arrays of [t_s, y] awaiting their Â_r
        self._t_seen = -np.inf  # newest sample time seen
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
        self._pending.append(cols[:, :2])
        self._t_seen = max(self._t_seen, float(t[-1]))
        self._resolve()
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
        for est in items:
            values = {e.name: e.value for e in est.theta}
            if all(n in values for n in RIPPLE_NAMES):
                k = bisect.bisect_right(self._hist_t, est.t_s)
                self._hist_t.insert(k, est.t_s)
                self._hist_a.insert(k, np.array([values[n] for n in RIPPLE_NAMES]))
        if self._hist_t:
            self._a_r = self._hist_a[-1]
            self._maybe_curve(self._hist_t[-1])
        self._resolve()
        self.estimates_logged += len(items)

    def _resolve(self, final: bool = False) -> None:
        """Send Â_rᵀS_r(y) for the pending samples whose Â_r is known (all of them if final)."""
        if not self._pending or not self._hist_t:
            return
        ty = np.concatenate(self._pending)
        settled = np.ones(len(ty), bool) if final else ty[:, 0] <= self._hist_t[-1]
        if len(ty) > PENDING_MAX:  # Estimates stopped coming: settle with the newest Â_r
            settled[:] = True
        self._pending = [ty[~settled]] if not settled.all() else []
        ty = ty[settled]
        k = np.searchsorted(np.asarray(self._hist_t), ty[:, 0], side="right") - 1
        ty, k = ty[k >= 0], k[k >= 0]
        if len(ty):
            a = np.stack(self._hist_a)[k]  # (n, 6): each sample's own Â_r
            force = np.einsum("ij,ij->i", ripple_regressor(ty[:, 1], self.pitch_m), a)
            self.rec.send_columns(PATHS["ripple_at_y"], [rr.TimeColumn(TIMELINE, duration=ty[:, 0])],
                                  rr.Scalars.columns(scalars=force))
        # samples still to come are later than every one seen; pending ones are later still
        needed = self._pending[0][0, 0] if self._pending else self._t_seen
        keep = max(bisect.bisect_right(self._hist_t, needed) - 1, 0)
        del self._hist_t[:keep], self._hist_a[:keep]

    def close(self) -> None:
        """Settle the samples still waiting for their Â_r; call before the stream ends."""
        self._resolve(final=True)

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
