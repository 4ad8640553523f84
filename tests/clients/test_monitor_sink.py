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
        assert np.allclose(v, expected, rtol=0, atol=1e-15)
