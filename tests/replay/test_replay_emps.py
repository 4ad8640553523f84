"""Replays on the EMPS measurements under the rig's own loop, measured as the benchmark's
reference script measures them (relative errors of position and force, edges dropped).

What the issue measured, and what these tests found (figures: BENCHMARKS.md, README):
the rigid published model gives 4.5 % force error on the estimation run; 37 % on the pulses
run is what a replay *without the pulses* gives (the pulses add 5 V to control_V; the rig's
loop only answers them): with them the rigid model is at 5.4 %.
"""
from __future__ import annotations

import numpy as np
import pytest

from arcdrive.clients.compose.replay import controller_factory, replay
from arcdrive.clients.compose.replay.emps import EmpsGains
from arcdrive.twin import Disturbance, Effects, FrictionParams, RippleParams, StageParams, TwinOptions

from _emps_replay import G_TAU

# Janot, Gautier & Brunot (2019): M, F_v, F_c, offset (tests/data/emps/README.md)
PUBLISHED = StageParams(95.1089 / G_TAU, FrictionParams(203.5034 / G_TAU, 20.3935 / G_TAU, 20.3935 / G_TAU),
                        RippleParams(0.06, ()),
                        TwinOptions(sample_period_s=1e-3, encoder_resolution_m=5e-8, stroke_min_m=-0.1,
                                    stroke_max_m=0.4))
PUBLISHED_EFFECTS = Effects((Disturbance(offset_v=3.1648 / G_TAU),))


def _replay(rec, twin, baseline=None):
    return replay(*twin, rec, controller_factory("emps", 1.0 / rec.sample_rate_hz), baseline)


def test_the_rigs_loop_is_the_one_the_data_show(emps_runs):
    rec = emps_runs["estimation"]
    q, r, u = rec.position_m, rec.reference_m, rec.input
    qf = 0.5 * (q[1:] + q[:-1])
    e, v = (r - q)[2:], (qf[1:] - qf[:-1]) / 1e-3
    (a, b), *_ = np.linalg.lstsq(np.column_stack([e, v]), u[2:], rcond=None)
    residual = np.linalg.norm(u[2:] - a * e - b * v) / np.linalg.norm(u[2:])
    g = EmpsGains()
    assert -b == pytest.approx(g.k_v_v_per_m_s, rel=1e-3)
    assert a / -b == pytest.approx(g.k_p_per_s, rel=1e-3)
    assert residual < 0.0025                       # 0.24 % in the issue


@pytest.fixture(scope="module")
def published(emps_runs):
    return {name: _replay(rec, (PUBLISHED, PUBLISHED_EFFECTS)) for name, rec in emps_runs.items()}


def test_the_published_rigid_model_replays_as_the_issue_measured(published):
    est = published["estimation"].twin_figures
    assert 0.044 <= est.input_relative_error <= 0.047         # the issue: 4.53 %
    assert est.position_relative_error < 2e-5


def test_the_pulses_run_needs_its_pulses(emps_runs, published):
    import dataclasses
    without = dataclasses.replace(emps_runs["pulses"], added_input=None)
    bare = _replay(without, (PUBLISHED, PUBLISHED_EFFECTS)).twin_figures.input_relative_error
    assert 0.36 <= bare <= 0.38                                  # the issue's 37.0 %
    assert published["pulses"].twin_figures.input_relative_error < 0.06   # with them: 5.4 %


@pytest.fixture(scope="module")
def twin_replays(emps_runs, emps_twin):
    twin, base, _ = emps_twin
    return {name: _replay(rec, twin, base) for name, rec in emps_runs.items()}


@pytest.mark.parametrize("run", ["estimation", "pulses"])
def test_the_twin_predicts_better_than_its_rigid_base(twin_replays, run):
    r = twin_replays[run]
    tw, rg = r.twin_figures, r.rigid_figures
    assert tw.position_relative_error <= rg.position_relative_error
    assert tw.input_relative_error < 0.9 * rg.input_relative_error
    # the base fit replays as the published model does (it reproduces it within 0.2 %)
    assert rg.input_relative_error == pytest.approx(0.0456 if run == "estimation" else 0.0536, abs=0.002)


def test_the_twin_halves_the_force_error_on_the_estimation_run(twin_replays):
    r = twin_replays["estimation"]
    # measured: 2.185 % against 4.563 % (0.479 of it); the issue asks for at most half
    assert r.twin_figures.input_relative_error <= 0.5 * r.rigid_figures.input_relative_error


@pytest.mark.xfail(strict=True, reason="not reached: the twin from the estimation run gives 4.00 % "
                   "against 5.36 % on the pulses run (0.75 of it): mass and friction that differ between "
                   "the runs, a ripple whose phase does not carry over, pulse edges answered a little "
                   "faster than the rig; no delay, current-loop lag or pulse scale tried reaches half "
                   "(ident README, Limits)")
def test_issue_target_the_twin_halves_the_force_error_on_the_pulses_run(twin_replays):
    r = twin_replays["pulses"]
    assert r.twin_figures.input_relative_error <= 0.5 * r.rigid_figures.input_relative_error
