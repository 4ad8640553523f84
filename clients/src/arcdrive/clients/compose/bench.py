"""Cost figures for ``arcdrive bench``: controller step, twin real-time factor, and (when those
packages provide them) codecs, analysis and the timed loop.

Every figure is measured beside a baseline in the same invocation, because this machine is
shared and noisy: a ratio to a trivial Python step moves far less than a time does.
"""
from __future__ import annotations

import math
import os
import platform
import time
from collections.abc import Callable

import numpy as np

from arcdrive.service.law import Controller, make_law
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage, StageParams


def _percentiles(ns: list[int]) -> dict:
    a = np.asarray(ns, dtype=float) / 1e3
    return {"p50_us": float(np.percentile(a, 50)), "p99_us": float(np.percentile(a, 99)),
            "mean_us": float(a.mean())}


def _timed(step: Callable[[int], None], n: int, after: Callable[[int], None] | None = None) -> list[int]:
    """ns spent in ``step(k)`` for k < n; ``after(k)`` runs untimed between steps."""
    clock = time.perf_counter_ns
    out = [0] * n
    for k in range(n):
        t0 = clock()
        step(k)
        out[k] = clock() - t0
        if after is not None:
            after(k)
    return out


class _Loop:
    """Law and twin in closed loop; only the law's step is timed."""

    def __init__(self, law_name: str, refs: list) -> None:
        self.stage = Stage(StageParams())
        self.refs = refs
        self.y, self.u = self.stage.read_m(), 0.0
        self.ctrl = None if law_name == "baseline_P" else Controller(make_law(law_name), self.y)

    def law(self, k: int) -> None:
        if self.ctrl is None:          # u = -K_p e: the cheapest law there is
            self.u = -5.4e3 * (self.y - self.refs[k].y_m)
        else:
            self.u = self.ctrl.step(self.y, self.refs[k]).u_V

    def plant(self, k: int) -> None:
        self.y = self.stage.step(self.u)


def controller_steps(steps: int = 20_000) -> dict:
    """Per-law step cost in a real closed loop on the twin (only the law is timed)."""
    ts = 0.4e-3
    traj = Sine(duration_s=steps * ts + 1.0)
    refs = [traj.sample(k * ts) for k in range(steps)]
    result: dict = {}
    for name in ("baseline_P", "PID", "DCARC1", "DCARC2"):
        loop = _Loop(name, refs)
        result[name] = _percentiles(_timed(loop.law, steps, loop.plant))
    base = result["baseline_P"]["p50_us"]
    for name in ("PID", "DCARC1", "DCARC2"):
        result[name]["p50_ratio_to_baseline"] = result[name]["p50_us"] / base
    return result


def twin_rate(steps: int = 20_000) -> dict:
    """Real-time factor of the twin (T_s over the cost of one sample), against a frictionless
    mass integrated by explicit Euler as the baseline plant."""
    stage = Stage(StageParams())
    u = [0.2 * math.sin(4.0 * k * 0.4e-3) + 0.05 for k in range(steps)]
    twin_ns = _timed(lambda k: stage.step(u[k]), steps)
    state = [0.0, 0.0]

    def euler(k: int) -> None:
        state[0] += 0.4e-3 * state[1]
        state[1] += 0.4e-3 * u[k] / 0.06
    base_ns = _timed(euler, steps)
    twin, base = _percentiles(twin_ns), _percentiles(base_ns)
    return {
        "twin": twin, "baseline_euler_mass": base,
        "real_time_factor_p50": 400.0 / twin["p50_us"],
        "real_time_factor_mean": 400.0 / twin["mean_us"],
        "cost_ratio_to_baseline_p50": twin["p50_us"] / base["p50_us"],
    }


def optional(module: str, **kwargs) -> dict | None:
    """Figures from another package's bench module, when it has one."""
    import importlib

    try:
        mod = importlib.import_module(module)
    except ImportError:
        return None
    return mod.run(**kwargs)


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def run_all(quick: bool = False) -> dict:
    steps = 5_000 if quick else 20_000
    out = {
        "machine": {"python": platform.python_version(), "processor": _cpu_model(), "cpus": os.cpu_count()},
        "controller_step": controller_steps(steps),
        "twin": twin_rate(steps),
    }
    for key, module, repeats in (("protocol", "arcdrive.clients.compose.bench_codecs", 200 if quick else 2000),
                                 ("analysis", "arcdrive.clients.compose.bench_analysis", 1 if quick else 3),
                                 ("monitor_sink", "arcdrive.clients.compose.bench_monitor", 1 if quick else 3),
                                 ("replay", "arcdrive.clients.compose.replay.bench", 1 if quick else 3)):
        figures = optional(module, repeats=repeats)
        if figures is not None:
            out[key] = figures
    return out
