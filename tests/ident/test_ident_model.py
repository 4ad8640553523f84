"""The model file: defaults, bundled files, and errors that name key, value and what is accepted."""
from __future__ import annotations

import pytest

from arcdrive.protocol.errors import ConfigError
from arcdrive.clients.ident import ModelSpec, bundled_models, load_model, parse_model
from arcdrive.clients.ident.model import KINDS


def test_default_is_the_paper_design_model():
    spec = load_model(None)
    assert (spec.mass, spec.viscous, spec.coulomb, spec.offset) == (True, True, "smooth", True)
    assert spec.coulomb_slope_s_per_m == 1000.0 and spec.ripple_pitch_m == 0.06
    assert spec.ripple_harmonics == (1, 3, 5) and spec.input_unit == "V"
    assert set(spec.search) == set(KINDS)


def test_bundled_dcarc_file_equals_the_default():
    assert {"dcarc", "emps"} <= set(bundled_models())
    bundled = load_model("dcarc")
    assert bundled == ModelSpec(name="dcarc")


def test_emps_file_is_the_reference_model():
    spec = load_model("emps")
    assert spec.input_unit == "N" and spec.coulomb == "sign" and spec.ripple_harmonics == ()
    assert (spec.cutoff_hz, spec.filter_order, spec.edge_samples, spec.decimation) == (100.0, 4, 50, 10)


def test_any_subset_and_other_pitch(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('[terms]\nmass = true\nviscous = false\ncoulomb = false\noffset = false\n'
                    '[ripple]\npitch_m = 0.032\nharmonics = [2, 4]\n[analysis]\nsearch = ["stribeck"]\n')
    spec = load_model(path)
    assert (spec.viscous, spec.coulomb, spec.offset) == (False, "none", False)
    assert spec.ripple_pitch_m == 0.032 and spec.ripple_harmonics == (2, 4) and spec.search == ("stribeck",)


@pytest.mark.parametrize(
    ("table", "words"),
    [
        ({"terms": {"masss": True}}, ["terms.masss", "True", "mass, viscous"]),
        ({"input": {"unit": "A"}}, ["input.unit", "'A'", "'V' or 'N'"]),
        ({"ripple": {"harmonics": [1, -3]}}, ["ripple.harmonics", "[1, -3]", "positive integers"]),
        ({"filter": {"cutoff_hz": 0}}, ["filter.cutoff_hz", "0", "> 0"]),
        ({"analysis": {"search": ["gravity"]}}, ["analysis.search", "gravity", "position_periodic"]),
        ({"plant": {}}, ["[plant]", "[terms]"]),
        ({"terms": {"mass": False, "viscous": False, "coulomb": "none", "offset": False}, "ripple": {"harmonics": []}},
         ["no term"]),
    ],
)
def test_bad_keys_raise_config_error_naming_key_value_and_accepted(table, words):
    with pytest.raises(ConfigError) as err:
        parse_model(table, "m.toml")
    for w in words:
        assert w in str(err.value)


def test_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_model(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[terms\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_model(bad)
