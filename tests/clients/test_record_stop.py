"""``Recorder.stop`` ends a recording without losing what had already arrived: batches queued
behind a busy writer are written before it returns (sans-IO: a fake drive hands the recorder's
callbacks the batches; the real writer writes the CSV)."""
import contextlib
import csv
import threading

from arcdrive.clients.recording import RecordWriter
from arcdrive.clients.recording.session import Recorder
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.protocol.messages import Telemetry, TelemetrySample

N = 50


class _Drive:
    """Only what the recorder uses: two subscriptions whose callbacks the test calls."""

    def __init__(self) -> None:
        self.tel = self.est = None

    def subscribe_telemetry(self, cb):
        self.tel = cb
        return self._sub_keep("tel", cb)

    def subscribe_estimates(self, cb):
        self.est = cb
        return self._sub_keep("est", cb)

    @contextlib.contextmanager
    def _sub_keep(self, name, cb):
        setattr(self, name, cb)
        yield type("Sub", (), {"rejected": 0})()


def batch(i: int) -> Telemetry:
    return Telemetry(tuple(TelemetrySample(i * N + k, (i * N + k) * 4e-4, 0.0, 0.0, 0.0, 0.0, 0.0,
                                           F.ENABLED) for k in range(N)))


def test_batches_received_before_stop_are_written(tmp_path, monkeypatch):
    drive = _Drive()
    path = tmp_path / "r.csv"
    gate = threading.Event()
    with RecordWriter(path) as writer:
        slow_write = writer.write_telemetry

        def held_write(*a, **kw):      # the writer is busy until the test lets it go
            gate.wait(5)
            return slow_write(*a, **kw)
        monkeypatch.setattr(writer, "write_telemetry", held_write)
        rec = Recorder(drive, writer, idle_timeout_s=10.0)
        done = {}
        t = threading.Thread(target=lambda: done.setdefault("s", rec.run()))
        t.start()
        while drive.tel is None:
            pass
        for i in range(6):                 # six batches arrive while the writer is held
            drive.tel(i, batch(i))
        rec.stop()
        drive.tel(6, batch(6))             # after the stop: not part of the recording
        gate.set()
        t.join(10)
    summary = done["s"]
    assert summary.ended_by == "interrupt" and summary.samples == 6 * N
    rows = list(csv.DictReader(path.open()))
    assert [int(r["cycle"]) for r in rows] == list(range(6 * N))
