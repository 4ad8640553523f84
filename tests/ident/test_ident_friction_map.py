"""Friction that varies along the stroke, planted in the twin (``friction_map``) and traced:
found and localized by the analyzer, taken by its friction-map family with the residual back
at the twin's own level, carried by ``--twin-out``, and, as law columns, tracked better by the
live law (DCARC1, the paper's sinusoid, 1 µm encoder, lockstep closed loop as the demo runs it).

The twin here has f_s = f_c (no stiction above Coulomb): the twin's stiction is itself an effect
the smooth S_f of eq. (7) follows only in part (``stribeck``), and would sit beside the band."""
from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest

pytest.importorskip("arcdrive.twin")

from arcdrive.clients.compose.simulate import run_closed_loop  # noqa: E402
from arcdrive.clients.ident import analyze, from_arrays  # noqa: E402
from arcdrive.clients.ident.frictionmap import hats  # noqa: E402
from arcdrive.clients.ident.text import format_report  # noqa: E402
from arcdrive.clients.ident.twinout import twin_toml  # noqa: E402
from arcdrive.protocol.effects import EffectKind, Term, map_knots, phi  # noqa: E402
from arcdrive.protocol.extensions_toml import checked  # noqa: E402
from arcdrive.service.law import Controller, make_law  # noqa: E402
from arcdrive.service.trajectory import Sine, Stroke  # noqa: E402
from arcdrive.twin import Stage, StageParams  # noqa: E402
from arcdrive.twin.config import effects_from_list, load_twin_config, parse_effect_spec  # noqa: E402

pytestmark = pytest.mark.slow

# 0.03 V more Coulomb friction at 15 mm, falling linearly to none at 0 and 30 mm
BAND = "friction_map:knots_m=0.0;0.015;0.03,coulomb_v=0;0.03;0"
BAND_M = (0.0, 0.03)


def _params() -> StageParams:
    p = StageParams()
    return dataclasses.replace(p, friction=dataclasses.replace(p.friction, stiction_v=p.friction.coulomb_v))


def _run(effects: list[str], extensions=()):
    stage = Stage(_params(), effects_from_list([parse_effect_spec(s) for s in effects]))
    return run_closed_loop(Controller(make_law("DCARC1", extensions=tuple(extensions))), stage,
                           Sine(duration_s=10.0).checked(Stroke()), duration_s=10.0)


@pytest.fixture(scope="module")
def clean():
    run = _run([])
    return run, analyze(from_arrays(run.t_s, run.y_m, run.u_V, run.y_d_m))


@pytest.fixture(scope="module")
def band():
    run = _run([BAND])
    return run, analyze(from_arrays(run.t_s, run.y_m, run.u_V, run.y_d_m))


def _map(result):
    return next(e for e in result.effects if e.kind == "friction_map")


def test_the_band_is_found_and_localized(band, clean):
    _, result = band
    assert result.effects[0].kind == "friction_map", [e.kind for e in result.effects]
    p = _map(result).params
    assert BAND_M[0] <= p["peak_m"] <= BAND_M[1]
    assert 0.02 <= p["peak_excess"] <= 0.04                    # 0.03 V planted at 15 mm
    where = result.where_base
    assert where.region_m is not None
    lo, hi = where.region_m
    assert lo < BAND_M[1] and hi > BAND_M[0] and hi - lo < 0.05   # overlaps the band, narrow
    assert where.direction == "both directions, sign of the velocity"
    assert "concentrated between" in where.sentence and "sign of the velocity" in where.sentence
    assert "friction_map" not in [e.kind for e in clean[1].effects]


def test_the_map_brings_the_residual_back_to_the_twins_own_level(band, clean):
    _, result = band
    _, ref = clean
    base_ratio = result.floor.ratio(result.base.residual_rms)
    final_ratio = result.floor.ratio(result.final.residual_rms)
    clean_ratio = ref.floor.ratio(ref.final.residual_rms)
    assert base_ratio > 5.0
    assert final_ratio <= 1.4 * clean_ratio, (base_ratio, final_ratio, clean_ratio)
    assert result.final_parts.holdout_rms < 0.5 * result.base_parts.holdout_rms


def test_the_band_left_to_the_rest_of_the_catalogue_is_never_said_complete(band):
    """The same record with the map left out of the search: the band is an effect outside the
    catalogue searched, and the summary says so (measured: 3.96 × the floor, no effect found)."""
    from arcdrive.clients.ident import ModelSpec

    without = analyze(from_arrays(*[getattr(band[0], k) for k in ("t_s", "y_m", "u_V", "y_d_m")]),
                      ModelSpec(search=tuple(k for k in ModelSpec().search if k != "friction_map")))
    text = format_report(without)
    assert not without.complete, without.floor.ratio(without.final.residual_rms)
    assert "explains all but the floor" not in text and "no significant unmodelled effect" not in text
    assert "unexplained" in text.splitlines()[1]


def test_the_clean_twin_record_and_the_mapped_band_end_near_their_floor(clean, band):
    """The twin starts from rest: 33 ms stuck (the reading unchanged) while the loop's force
    rises to f_s, a friction no function of the velocity gives, and the record ends 8.8 ms into
    a stop; both left out with the filter's reach, and said in the report's first lines. With
    them in the fit the clean record ended at 1.85 × its floor and the band at 2.50 × after the
    map; with the start's alone left out, 1.31 and 1.26; with both, 1.15 and 1.19."""
    _, ref = clean
    _, result = band
    assert ref.floor.ratio(ref.final.residual_rms) <= 1.25, ref.floor.ratio(ref.final.residual_rms)
    assert ref.complete and "explains all but the floor" in format_report(ref).splitlines()[1]
    assert result.floor.ratio(result.final.residual_rms) <= 1.25, result.floor.ratio(result.final.residual_rms)
    head = format_report(ref).splitlines()[:4]
    assert any("2 stops left out of the fit" in line and "stuck" in line for line in head), head


def test_law_columns_are_the_analyzers_hats_and_the_wire_takes_them(band):
    _, result = band
    specs = checked(result.law.specs, "law extensions")
    cols = [s for s in specs if s.kind is EffectKind.FRICTION_MAP]
    assert cols and all(s.term is Term.COULOMB_MAP for s in cols)
    knots = map_knots((s.term, s.parameter) for s in specs)
    assert np.allclose(knots, _map(result).params["knots_m"])
    y = np.linspace(-0.06, 0.06, 241)
    ours = hats(np.array(knots), y)
    for i, k in enumerate(knots):
        law = [phi(EffectKind.FRICTION_MAP, Term.COULOMB_MAP, k, 0.0, float(x), 1.0, knots) for x in y]
        assert np.allclose(law, ours[:, i] * (2 / np.pi) * np.arctan(1000.0), atol=1e-12)


def test_twin_out_carries_the_map(band):
    _, result = band
    params, effects = load_twin_config(tomllib.loads(twin_toml(result, "band.csv")))
    fmap = effects.friction_map
    assert fmap is not None and len(fmap.knots_m) == _map(result).params["knots"]
    dc, _ = fmap.levels(0.015)
    fc0 = result.final.parameters["coulomb"]
    assert params.friction.coulomb_v + dc == pytest.approx(fc0 + 0.03, abs=0.012)


def test_the_live_law_with_the_map_tracks_better(band):
    run, result = band
    specs = result.law.specs
    others = tuple(s for s in specs if s.kind is not EffectKind.FRICTION_MAP)
    without = _run([BAND], others).indices()
    with_map = _run([BAND], specs).indices()
    before = run.indices()
    assert with_map.L2e_um < 0.8 * without.L2e_um, (before, without, with_map)
    assert with_map.e_M_um < before.e_M_um
