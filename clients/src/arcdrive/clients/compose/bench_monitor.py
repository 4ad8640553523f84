"""Cost of the rerun monitor's sink, for ``arcdrive bench``: samples logged per second through
``RerunSink`` (telemetry in 50-sample batches with θ̂ every other batch, the ripple curve
included, into an .rrd file), against the target of twice the loop's 2.5 kHz, and against a
baseline in the same invocation: the same batches turned into the same numpy columns only."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
import rerun as rr

from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.protocol.messages import Estimates, Telemetry, TelemetrySample, ThetaEntry

PERIOD_S = 0.4e-3
TARGET_SAMPLES_PER_S = 2 * 2500.0
_THETA = (("M", "V*s^2/m", 0.06, 0.01, 0.2), ("B", "V*s/m", 0.25, 0.0, 1.0),
          ("A_f", "V", 0.06, 0.0, 0.3))


def batches(n: int) -> tuple[list[Telemetry], list[Estimates]]:
    tel = [Telemetry(tuple(TelemetrySample(c, c * PERIOD_S, 1e-3 * c, 1e-3 * c, 0.0, 0.1, 0.0, 0)
                           for c in range(50 * b, 50 * b + 50))) for b in range(n)]
    est = [Estimates(tel[2 * k + 1].samples[-1].t_s,
                     tuple(ThetaEntry(name, unit, v + 1e-4 * k, lo, hi)
                           for name, unit, v, lo, hi in _THETA)) for k in range(n // 2)]
    return tel, est


def log_all(sink: RerunSink, tel: list[Telemetry], est: list[Estimates]) -> None:
    for b, t in enumerate(tel):
        sink.telemetry([t])
        if b % 2:
            sink.estimates([est[b // 2]])


def _sink_once(tel, est, folder: Path) -> float:
    rec = rr.RecordingStream("arcdrive_bench")
    rec.save(folder / "bench.rrd")
    try:
        sink = RerunSink(rec)
        start = time.perf_counter()
        log_all(sink, tel, est)
        sink.close()
        return time.perf_counter() - start
    finally:
        rec.disconnect()


def _columns_once(tel) -> float:
    start = time.perf_counter()
    for t in tel:
        np.array([(s.t_s, s.y_m, s.y_d_m, s.e_m, s.u_v) for s in t.samples], dtype=np.float64)
    return time.perf_counter() - start


def run(repeats: int = 3, n: int = 100) -> dict:
    tel, est = batches(n)
    samples = 50 * n
    with tempfile.TemporaryDirectory() as tmp:
        sink_s = [_sink_once(tel, est, Path(tmp)) for _ in range(repeats)]
    base_s = [_columns_once(tel) for _ in range(repeats)]
    rate = samples / float(np.median(sink_s))
    return {"samples": samples, "repeats": repeats, "samples_per_s_p50": rate,
            "baseline_columns_per_s_p50": samples / float(np.median(base_s)),
            "cost_ratio_to_baseline": float(np.median(sink_s) / np.median(base_s)),
            "target_samples_per_s": TARGET_SAMPLES_PER_S}
