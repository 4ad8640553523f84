"""Law extensions: the kind table, the wire checks and the TOML form agree."""
import pytest

from arcdrive.protocol import codec, samples
from arcdrive.protocol import messages as m
from arcdrive.protocol.effects import KINDS, EffectKind, Term, kind_named
from arcdrive.protocol.errors import ConfigError, EncodeError, InconsistentFields
from arcdrive.protocol.extensions_toml import from_tables, to_dicts, to_toml
from arcdrive.runtime.tomlfile import parse_toml

P = EffectKind.POSITION_PERIODIC


def spec(**changes):
    base = dict(kind=P, term=Term.SIN, parameter=0.0133, theta0=0.0, theta_min=-0.1,
                theta_max=0.1, rate=500.0)
    return m.BasisSpec(**(base | changes))


@pytest.mark.parametrize("changes, words", [
    ({"term": Term.ABS_VELOCITY}, "not a term of position_periodic"),
    ({"parameter": 0.0}, "needs parameter > 0 (period_m)"),
    ({"kind": EffectKind.POSITION_SPRING, "term": Term.POSITION, "parameter": 1.0}, "takes no parameter"),
    ({"theta0": 0.2}, "outside"),
    ({"theta_min": 0.1}, "below theta_max"),
    ({"kind": EffectKind.INPUT_DELAY}, "none (not a law column)"),
])
def test_a_spec_the_law_cannot_run_is_refused_with_its_reason(changes, words):
    with pytest.raises(EncodeError, match=words.replace("(", r"\(").replace(")", r"\)")):
        codec.encode(m.LawExtensions((spec(**changes),)))


def test_a_column_given_twice_is_refused_on_both_paths():
    twice = m.LawExtensions((spec(), spec(theta0=0.05)))
    with pytest.raises(EncodeError, match="repeated"):
        codec.encode(twice)
    one = bytearray(codec.encode(m.LawExtensions((spec(), spec(term=Term.COS)))))
    one[8 + 16 + 1 + 42 + 1] = int(Term.SIN)     # (after the 16-byte origin) second spec's term := SIN
    with pytest.raises(InconsistentFields, match="repeated"):
        codec.decode(bytes(one))


def test_toml_round_trip_is_exact_and_checked_like_the_wire():
    specs = samples.law_extensions().specs
    assert from_tables(parse_toml(to_toml(specs), "t")["extensions"]) == specs
    bad = to_dicts(specs)
    bad[0]["term"] = "position"
    with pytest.raises(ConfigError, match=r"extensions: term POSITION is not a term of position_periodic"):
        from_tables(bad)
    bad = to_dicts(specs)
    bad[1]["speed"] = 1
    with pytest.raises(ConfigError, match=r"extensions\[1\].speed is not a known key"):
        from_tables(bad)


def test_every_kind_has_one_name_and_law_kinds_have_columns():
    assert {kind_named(i.name) for i in KINDS.values()} == set(EffectKind)
    assert all(KINDS[k].terms for k in (P, EffectKind.TIME_PERIODIC, EffectKind.POSITION_SPRING,
                                         EffectKind.FRICTION_ASYMMETRY, EffectKind.STRIBECK))
    with pytest.raises(ConfigError, match="accepted: position_periodic"):
        kind_named("cogging")
