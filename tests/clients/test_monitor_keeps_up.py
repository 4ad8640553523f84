"""The monitor keeps up: min/max decimation (hand-computed), the step up when it falls behind,
every part of the run in the log with its extremes, and a summary that counts what it left out."""
from __future__ import annotations

import contextlib
import threading
import time

import numpy as np

from arcdrive.clients.monitor.decimate import minmax_bins
from arcdrive.clients.monitor.session import BINS_S, LAG_HIGH_S, Monitor
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.protocol.messages import Estimates, Telemetry, TelemetrySample
from fake_daemon import PERIOD_S, theta_at
from test_monitor_sink import AllColumns

T = np.arange(10) * 0.4e-3
V = np.array([0.0, 5.0, 1.0, 2.0, -3.0, 4.0, 9.0, 0.0, 0.0, 1.0])


def test_a_bin_becomes_its_min_and_max_in_the_order_they_came():
    # 2 ms bins: samples 0-4 (0, 5, 1, 2, -3) and 5-9 (4, 9, 0, 0, 1)
    t, v = minmax_bins(T, V, 2e-3)
    assert np.allclose(t, [0.0, 1.6e-3, 2.0e-3, 3.6e-3], rtol=0, atol=1e-15)  # first, last of each
    assert v.tolist() == [5.0, -3.0, 9.0, 0.0]   # 5 came before -3; 9 before 0


def test_bins_of_one_or_two_samples_are_kept_as_they_are_and_columns_each_keep_their_own():
    t, v = minmax_bins(T, np.c_[V, -V], 1e-3)    # bins: 0-2, 3-4, 5-7, 8-9 (0.4 ms apart)
    assert np.allclose(t, T[[0, 2, 3, 4, 5, 7, 8, 9]], rtol=0, atol=1e-15)
    assert v[:, 0].tolist() == [0.0, 5.0, 2.0, -3.0, 9.0, 0.0, 0.0, 1.0]
    assert v[:, 1].tolist() == [-0.0, -5.0, -2.0, 3.0, -9.0, -0.0, -0.0, -1.0]
    t0, v0 = minmax_bins(T, V, 0.0)
    assert np.array_equal(t0, T) and np.array_equal(v0, V)      # 0: every sample


def test_a_sample_on_a_bin_edge_falls_in_the_bin_its_nanosecond_time_names():
    t = np.array([750 * PERIOD_S, 751 * PERIOD_S, 752 * PERIOD_S])   # 0.3 s is 0.29999999999999998
    assert minmax_bins(t, np.array([1.0, 2.0, 3.0]), 0.1)[1].tolist() == [1.0, 3.0]


class StubDrive:
    """Subscriptions whose callbacks a test thread calls, as zenoh's would."""

    def __init__(self) -> None:
        self.callbacks: dict[str, object] = {}
        self.subscribed = threading.Event()

    @contextlib.contextmanager
    def _sub(self, name, callback):
        self.callbacks[name] = callback
        if len(self.callbacks) == 3:
            self.subscribed.set()
        yield

    def subscribe_telemetry(self, callback):
        return self._sub("tel", callback)

    def subscribe_estimates(self, callback):
        return self._sub("est", callback)

    def subscribe(self, stream, callback):
        return self._sub(stream, callback)


class SlowSink(RerunSink):
    """Each telemetry call takes longer than the monitor may lag: the machine is too slow."""

    def telemetry(self, batches, bin_s=0.0):
        time.sleep(LAG_HIGH_S + 0.05)
        super().telemetry(batches, bin_s)


def _e(c: np.ndarray) -> np.ndarray:
    """A tracking error with a peak in every 100 ms: the one a plot must not lose."""
    return 1e-6 * np.sin(0.05 * c) + np.where(c % 250 == 117, 4e-6 * (1 + (c // 250) % 3), 0.0)


def test_a_monitor_that_falls_behind_decimates_every_part_and_keeps_every_peak():
    drive, rec = StubDrive(), AllColumns()
    sink = SlowSink(rec)
    monitor = Monitor(drive, sink, idle_timeout_s=5.0)
    n_batches, batch = 200, 50
    runner = threading.Thread(target=monitor.run, name="monitor")
    runner.start()
    try:
        assert drive.subscribed.wait(10)
        for b in range(n_batches):                       # 4 s of loop time in about 2 s
            c = np.arange(b * batch, (b + 1) * batch)
            e = _e(c)
            drive.callbacks["tel"](b, Telemetry(tuple(
                TelemetrySample(int(k), k * PERIOD_S, 0.0, 0.0, float(x), 0.0, 0.0)
                for k, x in zip(c, e))))
            if b % 2:
                drive.callbacks["est"](b // 2, Estimates(c[-1] * PERIOD_S, theta_at(b // 2)))
            time.sleep(0.01)
    finally:
        monitor.stop()
        runner.join(60)
    assert not runner.is_alive()
    total = n_batches * batch
    assert sink.samples_taken == total and sink.batches_taken == n_batches   # no tail dropped
    assert monitor.bin_max_s > 0 and sink.points_logged < total           # it did decimate
    e_log = np.concatenate(rec.sent["/tracking/e"])                      # µm
    assert len(e_log) == sink.points_logged
    c = np.arange(total)
    e = _e(c) * 1e6                                                      # µm, as the sink scales
    assert np.max(np.abs(e_log)) == np.max(np.abs(e))                     # the peak, exactly
    # every 100 ms of the run holds points, with the min and max of its samples
    t_log = _times(rec, "/tracking/e")
    window = np.round(c * PERIOD_S * 1e9).astype(np.int64) // 100_000_000
    window_log = np.round(t_log * 1e9).astype(np.int64) // 100_000_000
    assert set(window_log) == set(window)
    for w in set(window):
        assert e_log[window_log == w].max() == e[window == w].max(), w
        assert e_log[window_log == w].min() == e[window == w].min(), w
    text = monitor.summary()
    assert f"monitored {total} samples in {n_batches} batches, 100 estimates, 0 gaps" in text
    assert f"{total - sink.points_logged} samples not logged as points" in text
    assert f"bins of up to {monitor.bin_max_s * 1e3:g} ms" in text
    assert monitor.bin_max_s in BINS_S and monitor.lag_max_s > LAG_HIGH_S


def _times(rec: AllColumns, path: str) -> np.ndarray:
    return np.concatenate(rec.times[path])


def test_the_daemons_shutdown_event_is_named_in_the_event_log():
    """A SHUTDOWN event names no command: it is said as the daemon's shutdown, not as an
    answer to a command of unknown type ('? seq 0 rejected (OK)')."""
    from arcdrive.protocol.enums import EventKind
    from arcdrive.protocol.messages import Event
    said: list[str] = []
    monitor = Monitor(StubDrive(), RerunSink(AllColumns()), on_text=said.append)
    monitor._event(Event(t_s=1.5, kind=EventKind.SHUTDOWN))
    assert said == ["daemon shutting down: axis walked to disabled at 0 V"]
