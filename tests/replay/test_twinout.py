"""``analyze --twin-out``: every value of the twin against a hand calculation from the truth of a
synthetic recording (inverse dynamics, input in N through a gain, the clock starting at 3 s)."""
from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from arcdrive.clients.ident import analyze, from_arrays, parse_model
from arcdrive.clients.ident.twinout import base_toml, twin_toml
from arcdrive.twin.config import load_twin_config
from arcdrive.twin.effects import CableSpring, Disturbance, PositionPeriodic, TimePeriodic

G = 20.0             # N/V: the recording's input column is in V, the model in N
FS = 1000.0
T0 = 3.0             # s: the recording's clock does not start at 0
TRUTH = {"mass": 40.0, "viscous": 120.0, "coulomb": 15.0, "offset": -2.0, "k": 30.0,
         "P": 0.011, "s": 1.5, "c": -0.8, "f": 3.3, "ts": 0.9, "tc": 0.6}
MODEL = {"input": {"unit": "N", "hold": "sample"},
         "terms": {"coulomb": "sign"}, "ripple": {"harmonics": []},
         "filter": {"cutoff_hz": 100.0, "decimation": 4},
         "analysis": {"search": ["position_periodic", "time_periodic", "position_spring"]}}


@pytest.fixture(scope="module")
def fitted():
    t = T0 + np.arange(int(30 * FS)) / FS
    y = 0.1 * np.sin(0.9 * (t - T0)) + 0.03 * np.sin(2.3 * (t - T0) + 1.0) + 0.01 * np.sin(7.1 * (t - T0))
    v, a = np.gradient(y, t), np.gradient(np.gradient(y, t), t)
    tr = TRUTH
    th = 2 * np.pi * y / tr["P"]
    ph = 2 * np.pi * tr["f"] * t
    u_n = (tr["mass"] * a + tr["viscous"] * v + tr["coulomb"] * np.sign(v) + tr["offset"] + tr["k"] * y
           + tr["s"] * np.sin(th) + tr["c"] * np.cos(th) + tr["ts"] * np.sin(ph) + tr["tc"] * np.cos(ph))
    rec = from_arrays(t, np.round(y / 1e-7) * 1e-7, u_n, y, "synthetic")   # the column is u_n / G × G
    result = analyze(rec, parse_model(MODEL, "hand"))
    text = twin_toml(result, "synthetic.csv", input_scale=G)
    return result, text, load_twin_config(tomllib.loads(text))


def test_the_analysis_found_the_three_effects(fitted):
    result, _, _ = fitted
    # (the ripple may come as two neighbouring periods, which add up to it)
    assert {e.kind for e in result.effects} == {"position_periodic", "position_spring", "time_periodic"}


def test_stage_and_friction_are_the_fit_divided_by_the_gain(fitted):
    result, _, (params, _) = fitted
    theta = result.final.parameters
    assert params.mass_v_per_m_s2 == pytest.approx(theta["mass"] / G, rel=1e-9)
    assert params.friction.viscous_v_per_m_s == pytest.approx(theta["viscous"] / G, rel=1e-9)
    assert params.friction.coulomb_v == params.friction.stiction_v == pytest.approx(theta["coulomb"] / G, rel=1e-9)
    # and near the truth: 40 kg / 20 N/V = 2 V/(m/s²)
    assert params.mass_v_per_m_s2 == pytest.approx(2.0, rel=0.01)
    assert params.options.sample_period_s == pytest.approx(1e-3)
    assert params.options.encoder_resolution_m == pytest.approx(1e-7, rel=1e-6)


def test_each_effect_pushes_the_stage_as_the_hand_calculation(fitted):
    _, _, (_, effects) = fitted
    by_type = {type(e): e for e in effects.additive}
    ripples = [e for e in effects.additive if isinstance(e, PositionPeriodic)]
    tr = TRUTH
    for x in (-0.07, 0.004, 0.05):
        th = 2 * math.pi * x / tr["P"]
        # u = … + s sin + c cos: the stage feels −(s sin + c cos), in V
        hand = -(tr["s"] * math.sin(th) + tr["c"] * math.cos(th)) / G
        twin = sum(r.force_V(x, 0.0, 0.0) for r in ripples)
        assert twin == pytest.approx(hand, abs=0.02 * 1.7 / G)
        assert by_type[CableSpring].force_V(x, 0.0, 0.0) == pytest.approx(-tr["k"] * x / G, abs=0.03 * 3 / G)
    assert by_type[Disturbance].offset_v == pytest.approx(-tr["offset"] / G, abs=0.03 / G)
    for t_twin in (0.0, 0.123, 1.7):
        ph = 2 * math.pi * tr["f"] * (t_twin + T0)     # the twin's t = 0 is the recording's T0
        hand = -(tr["ts"] * math.sin(ph) + tr["tc"] * math.cos(ph)) / G
        assert by_type[TimePeriodic].force_V(0.0, 0.0, t_twin) == pytest.approx(hand, abs=0.02 * 1.1 / G)


def test_every_value_says_where_it_came_from(fitted):
    _, text, _ = fitted
    values = [ln for ln in text.splitlines() if "=" in ln and not ln.startswith(("#", "kind", "["))]
    assert values and all("#" in ln for ln in values), [ln for ln in values if "#" not in ln]
    mass_line = text.split("mass_v_per_m_s2")[1].split("\n")[0]
    kg = float(mass_line.split("M: ")[1].split(" kg")[0])              # the fitted value, in N units
    assert kg == pytest.approx(40.0, rel=0.01) and "/ 20 N/V" in mass_line


def test_the_base_model_is_the_base_fit_without_effects(fitted):
    result, _, _ = fitted
    params, effects = load_twin_config(tomllib.loads(base_toml(result, "synthetic.csv", G)))
    assert params.mass_v_per_m_s2 == pytest.approx(result.base.parameters["mass"] / G, rel=1e-9)
    assert [type(e) for e in effects.additive] == [Disturbance]


def test_each_written_effect_is_the_twin_kind_of_what_was_found(fitted):
    from arcdrive.protocol.effects import KINDS
    from arcdrive.twin.config import KIND_OF

    result, text, _ = fitted
    written = [t["kind"] for t in tomllib.loads(text)["effects"]]
    found = {e.kind for e in result.effects}
    # the offset is the declared disturbance Δ (no kind); every other entry maps back through
    # the twin's own table to a kind the analyzer reported
    assert written[0] == "disturbance" and KIND_OF["disturbance"] is None
    assert {KINDS[KIND_OF[w]].name for w in written[1:]} == found
