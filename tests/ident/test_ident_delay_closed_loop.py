"""The input delay from closed-loop recordings: the service's own loop (lockstep, DCARC1, the
paper's gains and sinusoid, the 1 µm encoder) on the twin. A twin with no delay reports none;
a real one-sample delay (0.4 ms) comes out at its size. Before the estimate was instrumented
and kept away from reversals, these recordings gave 0.56 ms and 0.87 ms (ident README); before
it was also judged away from them, the clean one, with the start's stop left out of the fit,
took 0.008 ms and a 1.24 mm ripple on the strength of the samples near the reversals.

Each of the two causes of that bias is also shown on its own (``dynamics`` docstring): the
encoder's quantum fed back by the loop (no friction), and friction through the reversals (no
quantum); each biases the plain least-squares estimate, and its remedy removes it."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("arcdrive.twin")

from arcdrive.clients.compose.simulate import run_closed_loop  # noqa: E402
from arcdrive.clients.compose.twin_check import COLUMNS, EFFECTS, record_service_run  # noqa: E402
from arcdrive.clients.ident import analyze, from_arrays, load, parse_columns  # noqa: E402
from arcdrive.clients.ident.dynamics import away_from_reversals, estimate_delay  # noqa: E402
from arcdrive.clients.ident.model import ModelSpec  # noqa: E402
from arcdrive.clients.ident.preprocess import prepare  # noqa: E402
from arcdrive.clients.ident.regress import base_design  # noqa: E402
from arcdrive.service.law import Controller, make_law  # noqa: E402
from arcdrive.service.trajectory import Sine, Stroke  # noqa: E402
from arcdrive.twin import Stage, StageParams  # noqa: E402
from arcdrive.twin.config import effects_from_list  # noqa: E402

pytestmark = pytest.mark.slow

DELAY_S = 0.0004                    # one sample at 2.5 kHz
DELAY = {"kind": "input_delay", "delay_s": DELAY_S}


def _service_delays(tmp_path, effects):
    path, _ = record_service_run(tmp_path, effects)
    result = analyze(load(path, parse_columns(COLUMNS)))
    return [e.params["delay_s"] for e in result.effects if e.kind == "input_delay"], result


@pytest.mark.parametrize("effects", [[], EFFECTS], ids=["clean twin", "demo effects"])
def test_a_twin_with_no_delay_reports_none(tmp_path, effects):
    delays, result = _service_delays(tmp_path, effects)
    assert delays == [], [(e.kind, e.params) for e in result.effects]
    if effects:                      # the real effects are still found beside it
        assert {"time_periodic", "position_periodic"} <= {e.kind for e in result.effects}
    else:                            # the twin's own stiction alone, and near the floor (measured 1.10)
        assert [e.kind for e in result.effects] == ["stribeck"], [(e.kind, e.params) for e in result.effects]
        assert result.floor.ratio(result.final.residual_rms) <= 1.25


@pytest.mark.parametrize("effects", [[], EFFECTS], ids=["clean twin", "demo effects"])
def test_a_real_delay_of_one_sample_comes_out_at_its_size(tmp_path, effects):
    delays, result = _service_delays(tmp_path, effects + [DELAY])
    assert len(delays) == 1, [(e.kind, e.params) for e in result.effects]
    assert delays[0] == pytest.approx(DELAY_S, abs=0.1e-3)


def _in_process(coulomb_v: float, resolution_m: float, delay_s: float):
    """DCARC1 on the sinusoid, 10 s, on the paper's stage with Coulomb = stiction. Its 60 mm
    ripple is what tells a delay from a change of M and B away from the reversals (on a pure
    sinusoid a shift of u is a phase; ident README, Limits)."""
    p = StageParams()
    p = replace(p, friction=replace(p.friction, coulomb_v=coulomb_v, stiction_v=coulomb_v),
                options=replace(p.options, encoder_resolution_m=resolution_m))
    effects = effects_from_list([DELAY | {"delay_s": delay_s}] if delay_s else [])
    run = run_closed_loop(Controller(make_law("DCARC1")), Stage(p, effects), Sine(duration_s=10.0).checked(Stroke()))
    spec = ModelSpec()
    prep = prepare(from_arrays(run.t_s, run.y_m, run.u_V, run.y_d_m), spec)
    return prep, spec, base_design(spec, prep)


@pytest.mark.parametrize("delay_s", [0.0, DELAY_S])
def test_the_loops_answer_to_the_encoder_biases_least_squares_and_not_the_instruments(delay_s):
    prep, spec, design = _in_process(0.0, 1e-6, delay_s)      # no friction: only the quantum
    use = prep.fit & away_from_reversals(prep, spec)
    plain = estimate_delay(prep, replace(design, Z=None), use, 0.05)
    instrumented = estimate_delay(prep, design, use, 0.05)
    assert plain > delay_s + 0.15e-3                         # measured: +0.27 to +0.36 ms
    assert instrumented == pytest.approx(delay_s, abs=0.02e-3)


@pytest.mark.parametrize("delay_s", [0.0, DELAY_S])
def test_friction_through_the_reversals_biases_the_estimate_unless_left_out(delay_s):
    prep, spec, design = _in_process(0.06, 1e-9, delay_s)    # no quantum: only friction
    spec = replace(spec, coulomb="sign")                     # the twin's shape, bar the reversals
    design = base_design(spec, prep)
    near = estimate_delay(prep, design, prep.fit, 0.05)
    away = estimate_delay(prep, design, prep.fit & away_from_reversals(prep, spec), 0.05)
    assert near > delay_s + 0.15e-3
    assert away == pytest.approx(delay_s, abs=0.03e-3)
    assert 0.8 < np.mean(away_from_reversals(prep, spec)) < 0.98   # a few tens of ms per reversal
