"""RerunSink: decoded telemetry and estimates into a rerun RecordingStream, column-wise.

A per-sample ``rr.log`` costs ~90 µs, more than a 2.5 kHz loop leaves; ``send_columns`` sends a
whole batch (or several queued batches joined) per entity in one call. The curve of the ripple
estimate over position changes only with θ̂, so it is logged at most ``curve_rate_hz``. A
caller that falls behind passes ``bin_s``: each series is then logged as the min and max of
each bin (``decimate``), and the counters say how many samples stand behind how many points.
Every series is drawn with rerun's MinMax aggregation, so that a plot narrower than its points
still shows the peaks (rerun's default averages them away).

What is logged is in the units an operator reads (``SERIES``): e in µm, u in V, positions in
mm, ripple forces in mV; θ̂ in its own unit. ``run`` prefixes every path ("/before/…"), so two
runs can be logged into one recording and compared side by side (``build_blueprint(runs=…)``);
a run's sink then also logs on ``RUN_TIMELINE``, loop time since the first cycle of its first
trajectory, so that the runs' plots line up cycle for cycle (what comes before that cycle is on
``TIMELINE`` alone). ``on_theta`` is told the (name, unit) of every θ̂ each time a new one
arrives (a law extended by ``augment``), for a blueprint that gives each its panel.

Zenoh keeps order within a key, not across keys: an Estimates can arrive before or after the
telemetry of the same instant. So Â_rᵀS_r(y) of a sample is computed once an Estimates at or
after its time has arrived, with the newest Â_r whose t_s ≤ the sample's t_s (``close()``
settles the rest with the newest one); samples older than the first Estimates get none.
"""
from __future__ import annotations

import bisect
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import rerun as rr

from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.messages import Estimates, Telemetry
from arcdrive.clients.units import unit_text as unit_label
from arcdrive.clients.monitor import ripple_plot
from arcdrive.clients.monitor.decimate import bin_index, minmax_bins
from arcdrive.clients.monitor.ripple import (
    PITCH_M, RIPPLE_NAMES, position_grid, ripple_force, ripple_regressor,
)

TIMELINE = "loop_time"
RUN_TIMELINE = "run_time"   # of a run's sink: loop time since its first trajectory started
# key -> (entity path under the run's prefix, scale from SI, unit shown, series names)
SERIES: dict[str, tuple[str, float, str, tuple[str, ...]]] = {
    "e": ("/tracking/e", 1e6, "µm", ("e",)),
    "u": ("/input/u", 1.0, "V", ("u",)),
    "position": ("/position/y", 1e3, "mm", ("y", "y_d")),
    "ripple_at_y": ("/ripple/at_y", 1e3, "mV", ("ripple at y",)),
}
PATHS = {key: path for key, (path, _, _, _) in SERIES.items()} | {
    "ripple_curve": "/ripple/curve", "events": "/events",
    "theta": "/theta/{name}",            # [θ̂, θ_min, θ_max] in the parameter's unit (eq. 9)
    "theta_true": "/theta/{name}/true",  # θ of the twin, where it is stated
    "theta_box": "/theta_box/{name}",    # where θ̂ sits in its box: 0 % = θ_min, 100 % = θ_max
}
ESTIMATE_COLOR, TRUE_COLOR, BOX_COLOR = [235, 130, 30], [70, 200, 110], [150, 150, 150]
CURVE_COLOR, AXIS_COLOR = [235, 130, 30], [170, 170, 170]
PENDING_MAX = 25_000  # samples (10 s at 2.5 kHz) held back at most for their Â_r
# a pixel column of a plot covers many samples: keep both extremes of it, not their average
AGGREGATION = rr.components.AggregationPolicy.MinMax


class RerunSink:
    """Logs to ``recording``. Call from one thread; rerun itself sends in the background.

    ``truth`` maps θ names to the twin's true values; each is drawn beside its estimate and
    the true ripple curve beside the estimated one.
    """

    def __init__(self, recording: rr.RecordingStream, pitch_m: float = PITCH_M,
                 curve_rate_hz: float = 10.0, run: str = "",
                 truth: Mapping[str, float] | None = None,
                 on_theta: Callable[[tuple[tuple[str, str], ...]], None] | None = None) -> None:
        self.rec, self.pitch_m = recording, pitch_m
        self.prefix = f"/{run.strip('/')}" if run.strip("/") else ""
        self.on_theta = on_theta
        self.t_origin_s: float | None = None   # RUN_TIMELINE's zero, once seen (runs only)
        self._theta_units: dict[str, str] = {}
        self.truth = dict(truth or {})
        self._curve_period_s = 1.0 / curve_rate_hz
        self._a_r: np.ndarray | None = None  # newest Â_r (by t_s), in RIPPLE_NAMES order
        self._hist_t: list[float] = []  # t_s of the Â_r in _hist_a, increasing
        self._hist_a: list[np.ndarray] = []
        self._pending: list[np.ndarray] = []  # (n, 2) arrays of [t_s, y] awaiting their Â_r
        self._t_seen = -np.inf  # newest sample time seen
        self.t_first_s = np.inf  # oldest
        self._theta_styled: set[str] = set()
        self._last_curve_t: float | None = None
        self._y_lo = self._y_hi = None
        self._bin_s = 0.0
        # samples taken (each logged as itself or within a bin's min and max), the points of e
        # that stand for them, and the samples that went into bins of more than two
        self.samples_taken = self.points_logged = self.samples_binned = 0
        self.batches_taken = self.estimates_logged = 0
        label = f"{self.prefix[1:]}: " if self.prefix else ""  # the run, where runs are overlaid
        for key, (_, _, unit, names) in SERIES.items():
            self.rec.log(self.path(key), rr.SeriesLines(names=[f"{label}{n} [{unit}]" for n in names],
                                                        aggregation_policy=AGGREGATION),
                         static=True)

    @property
    def t_logged_s(self) -> float:
        """Loop time of the newest telemetry sample taken (-inf before the first)."""
        return self._t_seen

    def path(self, key: str, **fields: str) -> str:
        return self.prefix + PATHS[key].format(**fields)

    def _send(self, key: str, t: np.ndarray, values_si: np.ndarray) -> int:
        """Log ``key``'s samples (decimated to ``self._bin_s``); the number of points sent."""
        _, scale, _, names = SERIES[key]
        t, values = minmax_bins(t, np.asarray(values_si, dtype=np.float64) * scale, self._bin_s)
        self._columns(self.path(key), t, values)
        return len(t)

    def _columns(self, path: str, t: np.ndarray, values: np.ndarray) -> None:
        """Scalars ``values`` (one row per time in ``t``) to ``path``, on RUN_TIMELINE too from
        the run's origin on."""
        t, values = np.asarray(t, dtype=np.float64), np.asarray(values, dtype=np.float64)
        both = np.zeros(len(t), bool) if self.t_origin_s is None else t >= self.t_origin_s
        for rows in (~both, both):
            if not rows.any():
                continue
            times = [rr.TimeColumn(TIMELINE, duration=t[rows])]
            if rows is both:
                times.append(rr.TimeColumn(RUN_TIMELINE, duration=t[rows] - self.t_origin_s))
            v = values[rows]
            scalars = rr.Scalars.columns(scalars=v.ravel())
            if v.ndim > 1 and v.shape[1] > 1:
                scalars = scalars.partition([v.shape[1]] * len(v))
            self.rec.send_columns(path, times, scalars)

    def _at(self, t_s: float) -> None:
        """Set the time of the next ``log`` calls."""
        self.rec.set_time(TIMELINE, duration=t_s)
        if self.t_origin_s is not None and t_s >= self.t_origin_s:
            self.rec.set_time(RUN_TIMELINE, duration=t_s - self.t_origin_s)
        elif self.prefix:
            self.rec.disable_timeline(RUN_TIMELINE)

    def telemetry(self, batches: Sequence[Telemetry], bin_s: float = 0.0) -> None:
        """One send_columns per entity for all ``batches`` (consecutive, in order); with
        ``bin_s`` > 0, each series as the min and max of every ``bin_s`` of loop time."""
        samples = [s for b in batches for s in b.samples]
        if not samples:
            return
        self._bin_s = bin_s
        if self.prefix and self.t_origin_s is None:
            self.t_origin_s = next((s.t_s for s in samples
                                    if s.flags & SampleFlags.TRAJECTORY_ACTIVE), None)
        cols = np.array([(s.t_s, s.y_m, s.y_d_m, s.e_m, s.u_v) for s in samples], dtype=np.float64)
        t, y = cols[:, 0], cols[:, 1]
        points = self._send("e", t, cols[:, 3])
        self._send("u", t, cols[:, 4])
        self._send("position", t, cols[:, 1:3])
        self._pending.append(cols[:, :2])
        self._t_seen = max(self._t_seen, float(t.max()))
        self.t_first_s = min(self.t_first_s, float(t.min()))
        self._resolve()
        lo, hi = float(y.min()), float(y.max())
        self._y_lo = lo if self._y_lo is None else min(lo, self._y_lo)
        self._y_hi = hi if self._y_hi is None else max(hi, self._y_hi)
        self.samples_taken += len(t)
        self.points_logged += points
        if points < len(t):
            _, counts = np.unique(bin_index(t, bin_s), return_counts=True)
            self.samples_binned += int(counts[counts > 2].sum())
        self.batches_taken += len(batches)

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
        new = [name for name in by_name if name not in self._theta_units]
        self._theta_units.update((name, units[name]) for name in new)
        if new and self.on_theta is not None:
            self.on_theta(tuple(self._theta_units.items()))
        for name, (times, rows) in by_name.items():
            self._style_theta(name, units[name])
            values = np.array(rows, dtype=np.float64)
            self._columns(self.path("theta", name=name), times, values)
            width = values[:, 2] - values[:, 1]
            share = np.where(width > 0, (values[:, 0] - values[:, 1]) / np.where(width > 0, width, 1.0), 0.5)
            self._columns(self.path("theta_box", name=name), times, 100.0 * share)
            if name in self.truth:
                self._columns(self.path("theta_true", name=name), times, np.full(len(times), self.truth[name]))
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

    def _style_theta(self, name: str, unit: str) -> None:
        if name in self._theta_styled:
            return
        shown = f" [{unit_label(unit)}]" if unit else ""
        # the box is kept in the data but drawn only in the θ-in-box view, so that the
        # estimate fills its own panel instead of reading as a flat line between the bounds
        self.rec.log(self.path("theta", name=name),
                     rr.SeriesLines(names=[f"{name} estimate{shown}", "min", "max"],
                                    colors=[ESTIMATE_COLOR, BOX_COLOR, BOX_COLOR], widths=[2.0, 1.0, 1.0],
                                    visible_series=[True, False, False],
                                    aggregation_policy=AGGREGATION), static=True)
        self.rec.log(self.path("theta_box", name=name), rr.SeriesLines(names=[name]), static=True)
        if name in self.truth:
            self.rec.log(self.path("theta_true", name=name),
                         rr.SeriesLines(names=[f"{name} true"], colors=[TRUE_COLOR], widths=[1.5]),
                         static=True)
        self._theta_styled.add(name)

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
            self._send("ripple_at_y", ty[:, 0], force)
        # samples still to come are later than every one seen; pending ones are later still
        needed = self._pending[0][0, 0] if self._pending else self._t_seen
        keep = max(bisect.bisect_right(self._hist_t, needed) - 1, 0)
        del self._hist_t[:keep], self._hist_a[:keep]

    def close(self) -> None:
        """Settle the samples still waiting for their Â_r, draw the last curve; call before the
        stream ends."""
        self._resolve(final=True)
        if self._a_r is not None and self._hist_t:
            self._last_curve_t = None
            self._maybe_curve(self._hist_t[-1])

    def _maybe_curve(self, t_s: float) -> None:
        if self._last_curve_t is not None and t_s - self._last_curve_t < self._curve_period_s:
            return
        assert self._a_r is not None
        lo = self._y_lo if self._y_lo is not None else 0.0
        hi = self._y_hi if self._y_hi is not None else 0.0
        x = position_grid(lo, hi, self.pitch_m)
        forces, colors, labels = [ripple_force(self._a_r, x, self.pitch_m)], [CURVE_COLOR], ["estimate"]
        true_a = [self.truth.get(n) for n in RIPPLE_NAMES]
        if all(v is not None for v in true_a):
            forces.append(ripple_force(np.array(true_a, dtype=np.float64), x, self.pitch_m))
            colors.append(TRUE_COLOR)
            labels.append("true")
        lo_mm, hi_mm = float(x[0] * 1e3), float(x[-1] * 1e3)
        f_lim = max(1e3 * float(np.max(np.abs(np.concatenate(forces)))), 1.0)  # mV
        scale = ripple_plot.force_scale(lo_mm, hi_mm, f_lim)
        grid = ripple_plot.axes(lo_mm, hi_mm, f_lim, scale)
        # a legend: one labelled point per curve, above the top left corner
        key_xy = [(lo_mm + (0.12 * i) * (hi_mm - lo_mm), -1.25 * f_lim * scale) for i in range(len(forces))]
        base = self.path("ripple_curve")
        self._at(t_s)
        self.rec.log(base + "/axes", rr.LineStrips2D(grid.strips, colors=AXIS_COLOR,
                                                     radii=rr.Radius.ui_points(0.75), draw_order=1.0))
        self.rec.log(base + "/ticks", rr.Points2D(grid.label_xy, labels=grid.labels, colors=AXIS_COLOR,
                                                  radii=rr.Radius.ui_points(0.1), show_labels=True))
        self.rec.log(base + "/force", rr.LineStrips2D(
            [ripple_plot.curve_points(x, f, scale) for f in forces], colors=colors,
            radii=rr.Radius.ui_points(1.5), draw_order=2.0))
        self.rec.log(base + "/key", rr.Points2D(key_xy, labels=labels, colors=colors,
                                                radii=rr.Radius.ui_points(4.0), show_labels=True))
        self._last_curve_t = t_s

    def text(self, t_s: float | None, message: str, level: str = "WARN") -> None:
        if t_s is not None:
            self._at(t_s)
        self.rec.log(self.path("events"), rr.TextLog(message, level=level))
