"""Cost of a replay: the 25 s EMPS estimation run (24 841 samples at 1 kHz) on the twin the
analyzer builds from it, under the rig's loop, twin and rigid base model (what one
``arcdrive replay`` computes); beside it, in the same invocation, the same loop on a
frictionless mass integrated by explicit Euler (the cheapest plant there is)."""
from __future__ import annotations

import os
import time
import tomllib
from pathlib import Path

import numpy as np

from arcdrive.clients.ident import analyze, load, load_model, parse_columns
from arcdrive.clients.ident.twinout import base_toml, twin_toml
from arcdrive.twin.config import load_twin_config

from . import controller_factory, replay
from .run import references

TARGET_S = 5.0
FIT = "time=time_s,position=position_m,input=control_V*35.15065188,reference=position_ref_m"
REPLAY = "time=time_s,position=position_m,input=control_V,reference=position_ref_m"


def emps_file() -> Path | None:
    """The repository's copy of the EMPS estimation run (or $ARCDRIVE_EMPS_DIR's)."""
    here = Path(__file__).resolve()
    for folder in filter(None, (os.environ.get("ARCDRIVE_EMPS_DIR"), Path.cwd() / "tests/data/emps",
                                *(p / "tests/data/emps" for p in here.parents))):
        path = Path(folder) / "emps_estimation.csv"
        if path.exists():
            return path
    return None


def run(repeats: int = 3) -> dict | None:
    path = emps_file()
    if path is None:
        return None
    result = analyze(load(path, parse_columns(FIT)), load_model("emps"))
    twin = load_twin_config(tomllib.loads(twin_toml(result, str(path), 35.15065188)))
    base = load_twin_config(tomllib.loads(base_toml(result, str(path), 35.15065188)))
    t0 = time.perf_counter()
    rec = load(path, parse_columns(REPLAY))
    load_s = time.perf_counter() - t0
    make = controller_factory("emps", 1.0 / rec.sample_rate_hz)
    times, twin_s, error = [], [], 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = replay(*twin, rec, make, base)
        times.append(time.perf_counter() - t0)
        twin_s.append(r.twin.elapsed_s)
        error = r.twin_figures.input_relative_error
    baseline = []
    refs = references(rec)
    for _ in range(repeats):
        law, x, v, T = make(), float(rec.position_m[0]), 0.0, 1.0 / rec.sample_rate_hz
        law.reset(x)
        t0 = time.perf_counter()
        for k in range(len(rec)):
            u = law.step(x, refs[k])
            x += T * v
            v += T * u / 2.7
        baseline.append(time.perf_counter() - t0)
    p50, base_p50 = float(np.median(times)), float(np.median(baseline))
    return {"samples": len(rec), "duration_s": float(rec.time_s[-1] - rec.time_s[0]), "repeats": repeats,
            "replay_p50_s": p50, "replay_max_s": float(max(times)), "twin_run_p50_s": float(np.median(twin_s)),
            "load_csv_s": load_s, "baseline_euler_loop_p50_s": base_p50, "ratio_to_baseline": p50 / base_p50,
            "input_relative_error": error, "target_s": TARGET_S}
