"""Encode/decode cost per message type, and the CPU share of streaming telemetry at 2.5 kHz.

Pure: returns numbers, prints nothing (``arcdrive bench`` formats them). Each figure is the
per-call time of a batch of calls, over ``repeats`` batches: p50 and p99 of those.
"""
import time
from collections.abc import Callable

from arcdrive.protocol import codec, samples
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.limits import TELEMETRY_N_DEFAULT, TELEMETRY_N_MAX

LOOP_RATE_HZ = 2500.0
CALLS_PER_BATCH = 20


def _percentiles(fn: Callable[[], object], repeats: int) -> dict[str, float]:
    per_call_us = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        for _ in range(CALLS_PER_BATCH):
            fn()
        per_call_us.append((time.perf_counter_ns() - t0) / CALLS_PER_BATCH / 1e3)
    per_call_us.sort()
    pick = lambda q: per_call_us[min(len(per_call_us) - 1, int(q * len(per_call_us)))]  # noqa: E731
    return {"p50": pick(0.50), "p99": pick(0.99)}


def run(repeats: int = 50) -> dict:
    """Timing of every message type and of telemetry at N = 1, 50 (default) and 250.

    Returns ``{"encode_us": {type: {"p50", "p99"}}, "decode_us": {...},
    "telemetry": {N: {"messages_per_s", "encode_us", "decode_us", "encode_cpu_percent",
    "decode_cpu_percent"}}, "repeats", "calls_per_batch", "loop_rate_hz"}``; CPU percent is
    of one core, from the p50 (and ``..._p99``) cost times LOOP_RATE_HZ / N messages per second.
    """
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ConfigError(f"repeats = {repeats!r}; a positive int is required")
    encode_us, decode_us = {}, {}
    for name, msg in samples.all_messages().items():
        data = codec.encode(msg, 1)
        encode_us[name] = _percentiles(lambda: codec.encode(msg, 1), repeats)
        decode_us[name] = _percentiles(lambda: codec.decode(data), repeats)
    telemetry = {}
    for n in (1, TELEMETRY_N_DEFAULT, TELEMETRY_N_MAX):
        msg = samples.telemetry(n)
        data = codec.encode(msg, 1)
        enc = _percentiles(lambda: codec.encode(msg, 1), repeats)
        dec = _percentiles(lambda: codec.decode(data), repeats)
        rate = LOOP_RATE_HZ / n
        telemetry[n] = {
            "messages_per_s": rate,
            "bytes": len(data),
            "encode_us": enc,
            "decode_us": dec,
            "encode_cpu_percent": enc["p50"] * rate / 1e4,
            "encode_cpu_percent_p99": enc["p99"] * rate / 1e4,
            "decode_cpu_percent": dec["p50"] * rate / 1e4,
        }
    return {"encode_us": encode_us, "decode_us": decode_us, "telemetry": telemetry,
            "repeats": repeats, "calls_per_batch": CALLS_PER_BATCH, "loop_rate_hz": LOOP_RATE_HZ}
