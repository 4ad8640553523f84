"""Cost of one analysis: a 60 s recording at 2.5 kHz (150 000 samples), eq. (7) model.

The recording is made by inverse dynamics (no simulation loop, so only the analysis is
timed): a multi-sine over a 0.4 m stroke, the paper's M, B, A_f, 1/3/5 ripple, two undeclared
effects (a 7 mm ripple and a 9 Hz vibration), force noise, 1 µm position quantization.
"""
from __future__ import annotations

import time

import numpy as np

from arcdrive.clients.ident.analysis import analyze
from arcdrive.clients.ident.model import ModelSpec
from arcdrive.clients.ident.recording import Recording, from_arrays


def recording(duration_s: float = 60.0, fs_hz: float = 2500.0, seed: int = 1) -> Recording:
    t = np.arange(int(duration_s * fs_hz)) / fs_hz
    comps = ((0.6, 0.11, 0.0), (0.25, 0.37, 1.0), (0.1, 1.3, 2.0), (0.04, 3.1, 0.5))
    y = 0.19 * sum(a * np.sin(2 * np.pi * f * t + p) for a, f, p in comps)
    v = np.gradient(y, t)
    a = np.gradient(v, t)
    w = 2 * np.pi / 0.06
    u = (0.06 * a + 0.25 * v + 0.06 * (2 / np.pi) * np.arctan(1000 * v)
         + 0.02 * np.sin(w * y) - 0.015 * np.sin(3 * w * y) + 0.01 * np.cos(5 * w * y)
         + 0.008 * np.sin(2 * np.pi * y / 0.007) + 0.006 * np.sin(2 * np.pi * 9.0 * t)
         + np.random.default_rng(seed).normal(0.0, 0.002, t.size))
    return from_arrays(t, np.round(y / 1e-6) * 1e-6, u, source="bench")


def run(repeats: int = 3) -> dict[str, float]:
    """Time ``analyze`` on the 150 000-sample recording; p50 and each run in seconds."""
    rec = recording()
    spec = ModelSpec(input_hold="sample")
    times, found = [], 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = analyze(rec, spec)
        times.append(time.perf_counter() - t0)
        found = len(result.effects)
    return {"samples": float(len(rec)), "p50_s": float(np.median(times)), "min_s": float(min(times)),
            "max_s": float(max(times)), "repeats": float(repeats), "effects_found": float(found)}
