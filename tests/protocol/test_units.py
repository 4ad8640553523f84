"""One unit-suffix rule (``arcdrive.protocol.units``) over every message field and config key."""
import dataclasses
import re
import typing

import pytest

from arcdrive.protocol import units
from arcdrive.protocol.fields import Items, Sub, table
from arcdrive.protocol.messages import PAPER_THETA
from arcdrive.protocol.payloads import CODECS


def _rows(cls, prefix=""):
    for r in table(cls):
        if isinstance(r, Sub):
            yield from _rows(r.cls, prefix + r.name + ".")
        elif isinstance(r, Items):
            yield from _rows(r.cls, prefix + r.name + ".")
        else:
            yield prefix + r.name, r


def _config_keys(cls, prefix=""):
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        t = hints[f.name]
        t = next((a for a in typing.get_args(t) if dataclasses.is_dataclass(a)), t)
        if isinstance(t, type) and dataclasses.is_dataclass(t):
            yield from _config_keys(t, prefix + f.name + ".")
        else:
            yield prefix + f.name


def test_the_suffix_table_finds_the_longest_suffix():
    assert units.unit_of("omega_rad_s") == "rad/s"
    assert units.unit_of("a_max_m_s2") == "m/s^2"
    assert units.unit_of("v_max_m_s") == "m/s"
    assert units.unit_of("t_s") == "s"
    assert units.unit_of("u_v") == "V"
    assert units.unit_of("cycle") == ""
    assert units.unit_of("v_max_mps") == "m/s"  # a legacy spelling still names its unit


def test_every_message_field_with_a_unit_suffix_has_that_unit_and_no_legacy_spelling():
    seen = 0
    for shape in CODECS.values():
        for name, row in _rows(shape.cls):
            suffix = units.suffix_of(row.name)
            assert suffix not in units.LEGACY, f"{shape.cls.__name__}.{name}: spell it " \
                f"{row.name[:-len(suffix)] + units.LEGACY[suffix]}"
            if suffix:
                seen += 1
                assert row.unit == units.unit_of(row.name), (shape.cls.__name__, name, row.unit)
    assert seen >= 20


def _leftovers(cls):
    return [k for k in _config_keys(cls) if units.suffix_of(k.rsplit(".", 1)[-1]) in units.LEGACY]


def test_no_service_config_key_uses_a_legacy_spelling():
    from arcdrive.service.config.schema import DaemonConfig
    assert _leftovers(DaemonConfig) == []


def test_no_twin_config_key_uses_a_legacy_spelling():
    from arcdrive.twin.effects import EFFECTS
    from arcdrive.twin.params import StageParams
    assert _leftovers(StageParams) == []
    for name, (cls, _) in EFFECTS.items():
        assert _leftovers(cls) == [], name


def test_every_twin_config_key_with_a_suffix_names_a_unit():
    from arcdrive.twin.params import StageParams
    keys = [k.rsplit(".", 1)[-1] for k in _config_keys(StageParams)]
    assert units.unit_of("mass_v_per_m_s2") == "V*s^2/m" == dict(PAPER_THETA)["M"]
    assert units.unit_of("viscous_v_per_m_s") == "V*s/m" == dict(PAPER_THETA)["B"]
    assert [units.unit_of(k) for k in ("coulomb_v", "stribeck_velocity_m_s", "pitch_m")] == \
        ["V", "m/s", "m"]
    assert sum(1 for k in keys if units.unit_of(k)) >= 12


_FA = {"kind": "friction_asymmetry"}
_PP = {"kind": "position_periodic", "period_m": 0.01}


@pytest.mark.parametrize(("section", "old", "new", "value"), [
    ("stage", "mass_V_per_mps2", "mass_v_per_m_s2", 0.06),
    ("friction", "coulomb_V", "coulomb_v", 0.06),
    ("friction", "stribeck_velocity_mps", "stribeck_velocity_m_s", 0.005),
    ("options", "input_limit_V", "input_limit_v", 5.0),
    (_FA, "viscous_delta_V_per_mps", "viscous_delta_v_per_m_s", 0.1),
    (_PP, "amplitude_V", "amplitude_v", 0.01),
])
def test_an_old_twin_key_is_refused_with_its_new_name(section, old, new, value):
    from arcdrive.protocol.errors import ConfigError
    from arcdrive.twin.config import load_twin_config

    def config(key):
        if isinstance(section, dict):
            return {"effects": [{**section, key: value}]}
        return {section: {key: value}}

    where = "effects[0]" if isinstance(section, dict) else section
    with pytest.raises(ConfigError, match=rf"{re.escape(where)}.*{old} is no longer a key; it is spelled {new}"):
        load_twin_config(config(old))
    load_twin_config(config(new))                          # the new spelling is accepted


def test_no_law_gain_key_uses_a_legacy_spelling_and_the_suffixed_ones_name_their_units():
    from arcdrive.service.law.controller import LAWS, gain_keys
    for law, entry in LAWS.items():
        assert _leftovers(entry.config) == [], law
        for name, cls in entry.nested.items():
            assert _leftovers(cls) == [], (law, name)
    # by hand: K_p e, K_i ∫e dt and K_d ė are volts; k1 e is a velocity (eq. 12)
    pid = {k: units.unit_of(k) for k in gain_keys("PID") if units.unit_of(k)}
    assert pid == {"k_p_v_per_m": "V/m", "k_i_v_per_m_per_s": "V/(m*s)", "k_d_v_per_m_s": "V*s/m"}
    assert units.unit_of("k1_per_s") == "1/s" and "k1_per_s" in gain_keys("DCARC1")


@pytest.mark.parametrize(("law", "old_gains", "old", "new"), [
    ("PID", {"k_p_V_per_m": 1.0}, "k_p_V_per_m", "k_p_v_per_m"),
    ("PID", {"k_i_V_per_m_s": 1.0}, "k_i_V_per_m_s", "k_i_v_per_m_per_s"),
    ("PID", {"k_d_V_per_mps": 1.0}, "k_d_V_per_mps", "k_d_v_per_m_s"),
    ("DCARC1", {"robust": {"delta_d_V": 0.1}}, "robust.delta_d_V", "delta_d_v"),
    ("DCARC2", {"robust": {"p0_mps": 0.02}}, "robust.p0_mps", "p0_m_s"),
])
def test_an_old_law_gain_key_is_refused_with_its_new_name(law, old_gains, old, new):
    from arcdrive.protocol.errors import ConfigError
    from arcdrive.service.law.controller import make_law
    with pytest.raises(ConfigError, match=rf"law\.{re.escape(old)} is no longer a key; it is spelled {new}\b"):
        make_law(law, old_gains)
    table, _, key = old.rpartition(".")
    value = old_gains[table][key] if table else old_gains[key]
    law_made = make_law(law, {table: {new: value}} if table else {new: value})   # the new spelling
    config = law_made.config.robust if table else law_made.config
    assert getattr(config, new) == value


def test_every_effect_parameter_is_spelled_in_its_unit():
    from arcdrive.protocol.effects import KINDS
    named = [info for info in KINDS.values() if info.parameter]
    assert len(named) >= 6
    for info in named:
        assert units.suffix_of(info.parameter) not in units.LEGACY, info.parameter
        assert units.unit_of(info.parameter) == info.parameter_unit, info.name


def _toml_keys(data, prefix=""):
    for k, v in data.items():
        if isinstance(v, dict):
            yield from _toml_keys(v, f"{prefix}{k}.")
        elif isinstance(v, list) and v and all(isinstance(i, dict) for i in v):
            for i, item in enumerate(v):
                yield from _toml_keys(item, f"{prefix}{k}[{i}].")
        else:
            yield prefix + k


def test_no_shipped_config_uses_a_legacy_spelling():
    import pathlib
    import tomllib
    root = pathlib.Path(__file__).resolve().parents[2]
    shipped = sorted([*root.glob("deploy/*.toml"), *root.glob("*/src/arcdrive/**/*.toml")])
    assert len(shipped) >= 4
    for path in shipped:
        keys = list(_toml_keys(tomllib.loads(path.read_text())))
        old = [k for k in keys if units.respelled(k.rsplit(".", 1)[-1])]
        assert old == [], f"{path.relative_to(root)}: {old}"
