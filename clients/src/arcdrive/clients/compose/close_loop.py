"""``arcdrive experiment close-loop``: run, record, analyze, extend the law, run again.

1. DCARC1 tracks the paper's sinusoid on the twin with undeclared effects switched on.
2. The run is written as a telemetry CSV (time, y, u, y_d) and analyzed from that file only:
   the analyzer never sees the twin's config.
3. Each accepted effect becomes extra adapted columns of the DCARC regressor (regressor.py,
   ExtraBasis): initial weight = the analyzer's fitted weight, projection box = the analyzer's
   +-3x amplitude, rate chosen so the normalised adaptation speed matches the paper's ripple
   weights: gamma = 500 * (box width / 0.14 V) * (0.5 / mean g^2 over the run).
4. The same run is repeated with the extended law, and both sets of indices are reported.

Effects whose basis needs more than (t, y_d, y_d') (an input delay, a mass step, which
theta_1 already adapts) are reported but not added.
"""
from __future__ import annotations

import csv
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from arcdrive.clients.compose.simulate import Run, run_closed_loop
from arcdrive.clients.ident import analyze, effect_basis, load, parse_columns
from arcdrive.service.law import Controller, Dcarc, DcarcConfig, ExtraBasis
from arcdrive.service.trajectory import Sine, Stroke
from arcdrive.twin import Stage, StageParams
from arcdrive.twin.config import effects_from_list, parse_effect_spec

RIPPLE_RATE = 500.0        # Gamma of the paper's ripple weights (Sec. 5.3)
RIPPLE_BOX_V = 0.14        # their projection box width, eq. (34)
MAX_RATE = 1e5
COLUMNS = "time=t_s,position=y_m,input=u_V,reference=y_d_m"


@dataclass(frozen=True)
class CloseLoopResult:
    analysis: dict
    extras: tuple[ExtraBasis, ...]
    skipped: tuple[str, ...]
    before: Run
    after: Run

    def to_dict(self) -> dict:
        def summary(run: Run) -> dict:
            d = run.indices().as_dict()
            d["theta_within_bounds"] = run.theta_within_bounds()
            return d
        return {
            "effects": self.analysis["effects"],
            "added": [{"name": e.name, "unit": e.unit, "theta0": e.theta0, "theta_min": e.theta_min,
                       "theta_max": e.theta_max, "rate": e.rate} for e in self.extras],
            "not_added": list(self.skipped),
            "before": summary(self.before),
            "after": summary(self.after),
            "analysis": {k: self.analysis[k] for k in ("base", "final", "holdout")},
        }


def write_telemetry_csv(run: Run, path: Path) -> None:
    """The columns a telemetry recording holds: time, measured position, command, reference."""
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "y_m", "u_V", "y_d_m"])
        for row in zip(run.t_s, run.y_m, run.u_V, run.y_d_m):
            w.writerow([repr(float(v)) for v in row])


def extras_from_analysis(result, run: Run) -> tuple[tuple[ExtraBasis, ...], tuple[str, ...]]:
    extras, skipped = [], []
    for b in effect_basis(result):
        if b.fn is None:
            skipped.append(f"{b.effect}: {b.name} (needs the whole trajectory)")
            continue
        fn = b.fn
        # the analyzer fits u = ... + theta_k phi_k; DCARC's u_a = -phi_d^T theta, so g = -phi_k
        g_vals = np.array([fn(y, v, t) for t, y, v in zip(run.t_s, run.y_d_m, run.v_d_mps)])
        mean_sq = float(np.mean(g_vals ** 2)) or 1.0
        box = b.theta_max - b.theta_min
        rate = min(RIPPLE_RATE * (box / RIPPLE_BOX_V) * (0.5 / mean_sq), MAX_RATE)
        extras.append(ExtraBasis(
            name=f"{b.effect}:{b.name}", unit=b.unit, g=lambda t, y, v, fn=fn: -fn(y, v, t),
            theta_min=b.theta_min, theta_max=b.theta_max, rate=rate,
            theta0=min(max(b.theta_fit, b.theta_min), b.theta_max)))
    return tuple(extras), tuple(skipped)


def run_close_loop(effect_specs: list[str], duration_s: float = 10.0,
                   params: StageParams | None = None, workdir: Path | None = None) -> CloseLoopResult:
    effects = effects_from_list([parse_effect_spec(s) for s in effect_specs])
    params = params or StageParams()
    trajectory = Sine(duration_s=duration_s).checked(Stroke())
    before = run_closed_loop(Controller(Dcarc(DcarcConfig.dcarc1())), Stage(params, effects), trajectory)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(workdir or tmp) / "close_loop_before.csv"
        write_telemetry_csv(before, path)
        result = analyze(load(path, parse_columns(COLUMNS)))
    extras, skipped = extras_from_analysis(result, before)
    law = Dcarc(DcarcConfig.dcarc1(extras=extras))
    after = run_closed_loop(Controller(law), Stage(params, effects), trajectory)
    return CloseLoopResult(result.to_dict(), extras, skipped, before, after)
