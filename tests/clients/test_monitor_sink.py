"""RerunSink alone: each sample's ripple value uses the right Â_r whatever the arrival order."""
from __future__ import annotations

import random

import numpy as np

from arcdrive.clients.monitor.ripple import RIPPLE_NAMES, ripple_regressor
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.protocol.messages import Estimates, Telemetry, TelemetrySample
from fake_daemon import PERIOD_S, theta_at


class CapturingRecording:
    """Stands in for rr.RecordingStream: keeps what is sent to /ripple/at_y."""

    def __init__(self) -> None:
        self.t: list[np.ndarray] = []
        self.v: list[np.ndarray] = []

    def log(self, *args, **kw) -> None:
        pass

    def set_time(self, *args, **kw) -> None:
        pass

    def disable_timeline(self, *args, **kw) -> None:
        pass

    def send_columns(self, path, indexes, columns) -> None:
        if path == "/ripple/at_y":
            self.t.append(np.asarray(indexes[0].as_arrow_array().cast("int64")) * 1e-9)
            self.v.append(np.asarray(list(columns)[0].as_arrow_array().flatten()))


def test_ripple_at_y_uses_the_newest_estimate_not_after_each_sample_in_any_arrival_order():
    y = lambda c: 0.001 * c  # noqa: E731  a ramp, so that S_r(y) differs from sample to sample
    tel = [Telemetry(tuple(TelemetrySample(c, c * PERIOD_S, y(c), y(c), 0.0, 0.0, 0.0)
                           for c in range(50 * b, 50 * b + 50))) for b in range(10)]
    est = [Estimates(tel[2 * k + 1].samples[-1].t_s, theta_at(k)) for k in range(5)]
    t_est = np.array([e.t_s for e in est])
    a_r = np.array([[e.value for e in x.theta if e.name in RIPPLE_NAMES] for x in est])
    rng = random.Random(4)
    for _ in range(50):
        a, b, merged = list(tel), list(est), []
        while a or b:  # a random interleaving that keeps each key's own order
            merged.append(a.pop(0) if a and (not b or rng.random() < 0.6) else b.pop(0))
        rec = CapturingRecording()
        sink = RerunSink(rec)
        for m in merged:
            (sink.telemetry if isinstance(m, Telemetry) else sink.estimates)([m])
        sink.close()
        t, v = np.concatenate(rec.t), np.concatenate(rec.v)
        order = np.argsort(t)
        t, v = t[order], v[order]
        cycles = np.round(t / PERIOD_S).astype(int)
        assert np.array_equal(cycles, np.arange(99, 500))  # from the first estimate (cycle 99) on
        k = np.searchsorted(t_est, t + 1e-9, side="right") - 1
        expected = np.einsum("ij,ij->i", ripple_regressor(y(cycles)), a_r[k])
        assert np.allclose(v, 1e3 * expected, rtol=0, atol=1e-12)  # logged in mV


class AllColumns(CapturingRecording):
    """Keeps every column sent, by path, and every static SeriesLines logged."""

    def __init__(self) -> None:
        super().__init__()
        self.sent: dict[str, list[np.ndarray]] = {}
        self.times: dict[str, list[np.ndarray]] = {}   # loop time in s of what was sent
        self.logged: dict[str, list] = {}

    def log(self, path, archetype, **kw) -> None:
        self.logged.setdefault(path, []).append(archetype)

    def send_columns(self, path, indexes, columns) -> None:
        array = list(columns)[0].as_arrow_array()
        values = np.asarray(array.flatten().flatten() if hasattr(array.flatten(), "flatten") else array.flatten())
        self.sent.setdefault(path, []).append(values)
        self.times.setdefault(path, []).append(np.asarray(indexes[0].as_arrow_array().cast("int64")) * 1e-9)


def _one_batch(truth=None, run=""):
    from arcdrive.protocol.messages import ThetaEntry
    rec = AllColumns()
    sink = RerunSink(rec, truth=truth, run=run)
    sink.telemetry([Telemetry((TelemetrySample(0, 0.0, 0.012, 0.0125, 5e-7, 0.25, 0.0),
                               TelemetrySample(1, PERIOD_S, 0.013, 0.0126, -4e-7, -0.5, 0.0)))])
    sink.estimates([Estimates(PERIOD_S, (ThetaEntry("M", "V*s^2/m", 0.05, 0.02, 0.1),))])
    sink.close()
    return rec


def test_series_are_logged_in_the_units_an_operator_reads():
    rec = _one_batch()
    assert np.allclose(np.concatenate(rec.sent["/tracking/e"]), [0.5, -0.4])          # µm
    assert np.allclose(np.concatenate(rec.sent["/input/u"]), [0.25, -0.5])            # V
    assert np.allclose(np.concatenate(rec.sent["/position/y"]), [12.5, 12.0, 12.6, 13.0])  # mm: y, y_d
    assert np.allclose(np.concatenate(rec.sent["/theta/M"]), [0.05, 0.02, 0.1])       # own unit
    assert np.allclose(np.concatenate(rec.sent["/theta_box/M"]), [37.5])              # % of its box
    assert "/theta/M/true" not in rec.sent


def test_true_values_are_drawn_where_stated_and_runs_get_their_own_paths():
    rec = _one_batch(truth={"M": 0.06}, run="before")
    assert np.allclose(np.concatenate(rec.sent["/before/theta/M/true"]), [0.06])
    assert all(path.startswith("/before/") for path in rec.sent)
    names = rec.logged["/before/tracking/e"][0].names.as_arrow_array().to_pylist()
    assert names == ["before: e [µm]"]  # told apart where both runs' errors are overlaid


def test_every_name_the_viewer_draws_is_in_its_font():
    """rerun 0.41 panics on a glyph its one font (Inter) lacks, e.g. "ᵀ" (U+1D40)."""
    from arcdrive.clients.monitor.blueprint import VIEW_CHARSET, build_blueprint, view_names
    from arcdrive.protocol.messages import PAPER_THETA
    rec = _one_batch(truth={"M": 0.06})
    texts = view_names(build_blueprint(), containers=True)
    texts += view_names(build_blueprint(runs=("before", "after")), containers=True)
    for archetypes in rec.logged.values():
        for a in archetypes:
            for field in ("names", "labels"):
                batch = getattr(a, field, None)
                if batch is not None:
                    texts += [str(v) for v in batch.as_arrow_array().to_pylist()]
    assert any("µm" in t for t in texts) and any("M estimate [V·s²/m]" in t for t in texts)
    bad = {t: sorted(set(t) - VIEW_CHARSET) for t in texts if set(t) - VIEW_CHARSET}
    assert not bad, bad
    assert all(set(n) <= VIEW_CHARSET for n, _ in PAPER_THETA)
