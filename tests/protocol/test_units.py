"""One unit-suffix rule (``arcdrive.protocol.units``) over every message field and config key."""
import dataclasses
import typing

import pytest

from arcdrive.protocol import units
from arcdrive.protocol.fields import Items, Sub, table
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


@pytest.mark.xfail(strict=True, reason="issue 13, open: the twin's stage keys still spell "
                   "mass_V_per_mps2, viscous_V_per_mps, coulomb_V …; renaming them changes every "
                   "twin config and the analyzer's --twin-out")
def test_no_twin_config_key_uses_a_legacy_spelling():
    from arcdrive.twin.params import StageParams
    assert _leftovers(StageParams) == []
