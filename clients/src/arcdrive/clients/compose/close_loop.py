"""``arcdrive experiment close-loop``: run, record, analyze, extend the law, run again.

1. DCARC1 tracks the paper's sinusoid on the twin with undeclared effects switched on.
2. The run is written as a telemetry CSV (time, y, u, y_d) and analyzed from that file only:
   the analyzer never sees the twin's config.
3. Each accepted effect becomes law extensions (``ident.law_extensions``: BasisSpec data, the
   same a daemon takes from ``arcdrive augment``): initial weight = the analyzer's fitted
   weight, projection box = +-3x amplitude, rate normalised to the paper's ripple weights.
4. The same run is repeated with the extended law, and both sets of indices are reported.

Effects the law cannot take (an input delay, a mass step, which theta_1 already adapts) are
reported but not added.
"""
from __future__ import annotations

import csv
import tempfile
from dataclasses import dataclass
from pathlib import Path

from arcdrive.clients.compose.simulate import Run, run_closed_loop
from arcdrive.clients.ident import analyze, law_extensions, load, parse_columns
from arcdrive.protocol.extensions_toml import to_dicts
from arcdrive.protocol.messages import BasisSpec
from arcdrive.service.law import Controller, make_law
from arcdrive.service.trajectory import Sine, Stroke
from arcdrive.twin import Stage, StageParams
from arcdrive.twin.config import effects_from_list, parse_effect_spec

COLUMNS = "time=t_s,position=y_m,input=u_V,reference=y_d_m"


@dataclass(frozen=True)
class CloseLoopResult:
    analysis: dict
    extras: tuple[BasisSpec, ...]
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
            "added": to_dicts(self.extras),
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


def run_close_loop(effect_specs: list[str], duration_s: float = 10.0,
                   params: StageParams | None = None, workdir: Path | None = None) -> CloseLoopResult:
    effects = effects_from_list([parse_effect_spec(s) for s in effect_specs])
    params = params or StageParams()
    trajectory = Sine(duration_s=duration_s).checked(Stroke())
    before = run_closed_loop(Controller(make_law("DCARC1")), Stage(params, effects), trajectory)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(workdir or tmp) / "close_loop_before.csv"
        write_telemetry_csv(before, path)
        result = analyze(load(path, parse_columns(COLUMNS)))
    law = law_extensions(result)
    after = run_closed_loop(Controller(make_law("DCARC1", extensions=law.specs)),
                            Stage(params, effects), trajectory)
    return CloseLoopResult(result.to_dict(), law.specs, law.skipped, before, after)
