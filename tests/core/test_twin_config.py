"""Twin TOML config: every key reachable, every bad key refused with what is accepted."""
import pytest

from arcdrive.protocol.errors import ConfigError
from arcdrive.twin import CableSpring, FrictionAsymmetry, PositionPeriodic
from arcdrive.twin.config import load_twin_config, parse_effect_spec

TOML = """
[stage]
mass_v_per_m_s2 = 0.02
[friction]
stiction_v = 0.09
[ripple]
pitch_m = 0.05
harmonics = [[1, 0.01, 0.0]]
[options]
input_limit_v = 4.0
seed = 3
[[effects]]
kind = "cable_spring"
stiffness_v_per_m = 0.8
centre_m = 0.01
[[effects]]
kind = "friction_asymmetry"
coulomb_delta_v = 0.01
"""


def test_file_round_trip(tmp_path):
    path = tmp_path / "twin.toml"
    path.write_text(TOML)
    params, effects = load_twin_config(path)
    assert params.mass_v_per_m_s2 == 0.02 and params.friction.stiction_v == 0.09
    assert params.ripple.pitch_m == 0.05 and params.ripple.harmonics == ((1, 0.01, 0.0),)
    assert params.options.input_limit_v == 4.0 and params.options.seed == 3
    assert effects.additive == (CableSpring(0.8, 0.01),)
    assert effects.friction_asymmetry == FrictionAsymmetry(coulomb_delta_v=0.01)


@pytest.mark.parametrize("data, fragment", [
    ({"stagee": {}}, "unknown section"),
    ({"friction": {"coulomb": 0.1}}, "accepted: ['coulomb_v'"),
    ({"friction": {"coulomb_v": 0.1, "stiction_v": -0.05}}, "friction.stiction_v = -0.05; a number in [0.0, inf] V"),
    ({"options": {"computation_delay_samples": 2}}, "options.computation_delay_samples = 2; an integer in [0, 1]"),
    ({"effects": [{"kind": "magnetic_gremlin"}]}, "accepted: ['cable_spring'"),
    ({"effects": [{"kind": "position_periodic", "period_m": -1.0, "amplitude_v": 0.1}]},
     "(position_periodic).period_m = -1.0; a number in (0.0, inf] m"),
    ({"effects": [{"kind": "time_periodic", "frequency_hz": 3.0, "amplitude_v": float("nan")}]}, "finite"),
    ({"stage": {"mass_v_per_m_s2": 0.0}}, "stage.mass_v_per_m_s2 = 0.0; a number in (0.0, inf]"),
])
def test_bad_config_is_refused_with_what_is_accepted(data, fragment):
    with pytest.raises(ConfigError, match=None) as info:
        load_twin_config(data)
    assert fragment in str(info.value)


def test_a_wrong_stage_key_lists_only_what_the_stage_section_holds():
    with pytest.raises(ConfigError) as info:
        load_twin_config({"stage": {"mass": 0.06}})
    assert str(info.value) == "stage: unknown key(s) ['mass']; accepted: ['mass_v_per_m_s2']"
    with pytest.raises(ConfigError, match=r"stage: unknown key\(s\) \['friction'\]"):
        load_twin_config({"stage": {"friction": {"coulomb_v": 0.1}}})   # a section, not a key


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="(?i)no such file"):
        load_twin_config(tmp_path / "absent.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[stage\nmass = ")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_twin_config(bad)


def test_cli_effect_spec():
    spec = parse_effect_spec("position_periodic:period_m=0.0237,amplitude_v=0.01")
    _, effects = load_twin_config({"effects": [spec]})
    assert effects.additive == (PositionPeriodic(period_m=0.0237, amplitude_v=0.01),)
    with pytest.raises(ConfigError, match="not a number"):
        parse_effect_spec("time_periodic:frequency_hz=fast")
    with pytest.raises(ConfigError, match="not key=value"):
        parse_effect_spec("time_periodic:frequency_hz")


def test_every_twin_effect_maps_onto_the_analyzers_kinds():
    from arcdrive.clients.ident import FAMILIES
    from arcdrive.protocol.effects import KINDS
    from arcdrive.twin.config import EFFECT_KINDS, KIND_OF

    assert set(KIND_OF) == set(EFFECT_KINDS)
    for name, kind in KIND_OF.items():
        if kind is not None:
            assert KINDS[kind].name in FAMILIES, name
    assert KIND_OF["cable_spring"] is KIND_OF["position_spring"]
