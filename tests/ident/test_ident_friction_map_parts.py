"""The friction map's parts, each against a hand calculation: the protocol's hats, the wire's
check of a knot, the law's columns, the twin's levels and its config errors."""
from __future__ import annotations

import numpy as np
import pytest

from arcdrive.clients.ident.frictionmap import hats
from arcdrive.protocol.effects import EffectKind, Term, hat, map_knots, phi
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.extensions_toml import checked
from arcdrive.protocol.messages import BasisSpec
from arcdrive.service.law import extensions as ext

KNOTS = (-0.02, 0.01, 0.05)


def test_hats_by_hand():
    # at 0.0: 2/3 of the way from -0.02 to 0.01, so B_0 = 1/3, B_1 = 2/3, B_2 = 0
    assert [hat(KNOTS, k, 0.0) for k in KNOTS] == pytest.approx([1 / 3, 2 / 3, 0.0])
    assert [hat(KNOTS, k, 0.03) for k in KNOTS] == pytest.approx([0.0, 0.5, 0.5])
    assert [hat(KNOTS, k, -0.5) for k in KNOTS] == [1.0, 0.0, 0.0]   # held beyond the ends
    assert [hat(KNOTS, k, 0.5) for k in KNOTS] == [0.0, 0.0, 1.0]
    y = np.linspace(-0.1, 0.1, 401)
    ours = hats(np.array(KNOTS), y)
    assert np.allclose(ours.sum(axis=1), 1.0)
    assert np.allclose(ours, [[hat(KNOTS, k, float(x)) for k in KNOTS] for x in y])


def _spec(term: Term, knot: float, theta0: float = 0.01) -> BasisSpec:
    return BasisSpec(EffectKind.FRICTION_MAP, term, knot, theta0, -0.05, 0.05, 100.0)


def test_the_wire_takes_knots_of_any_sign_and_refuses_a_negative_period():
    specs = tuple(_spec(Term.COULOMB_MAP, k) for k in KNOTS) + (_spec(Term.VISCOUS_MAP, 0.01),)
    assert checked(specs, "x") == specs
    with pytest.raises(ConfigError, match="parameter > 0"):
        checked((BasisSpec(EffectKind.POSITION_PERIODIC, Term.SIN, -0.01, 0.0, -0.1, 0.1, 1.0),), "x")
    with pytest.raises(ConfigError, match="not a term of friction_map"):
        checked((BasisSpec(EffectKind.FRICTION_MAP, Term.SIN, 0.01, 0.0, -0.1, 0.1, 1.0),), "x")


def test_the_laws_columns_use_the_sets_knots():
    specs = tuple(_spec(Term.COULOMB_MAP, k) for k in KNOTS) + (_spec(Term.VISCOUS_MAP, 0.01),)
    knots = ext.knots(specs)
    assert knots == KNOTS == map_knots((s.term, s.parameter) for s in specs)
    sf = (2 / np.pi) * np.arctan(1000.0 * 0.02)
    # y = 0, v = 0.02: S_f(v) B_i(0) and v B_1(0)
    got = [ext.phi_k(s, 0.0, 0.0, 0.02, knots) for s in specs]
    assert got == pytest.approx([sf / 3, 2 * sf / 3, 0.0, 0.02 * 2 / 3])
    assert phi(EffectKind.FRICTION_MAP, Term.COULOMB_MAP, 0.01, 0.0, 0.0, -0.02, knots) == pytest.approx(-2 * sf / 3)
    assert ext.names(specs)[0] == ("x1_fm_fc", "V") and ext.names(specs)[3] == ("x4_fm_b", "V*s/m")


def test_the_twins_map_levels_and_its_errors():
    pytest.importorskip("arcdrive.twin")
    from arcdrive.twin import FrictionMap, StageParams
    from arcdrive.twin.config import effects_from_list, parse_effect_spec
    from arcdrive.twin.plant import friction_levels

    fmap = FrictionMap(KNOTS, (0.0, 0.03, 0.0), (0.0, 0.0, 0.1))
    assert fmap.levels(0.0) == pytest.approx((0.02, 0.0))
    assert fmap.levels(0.03) == pytest.approx((0.015, 0.05))
    assert fmap.levels(1.0) == (0.0, 0.1)
    effects = effects_from_list([parse_effect_spec("friction_map:knots_m=-0.02;0.01;0.05,coulomb_v=0;0.03;0")])
    p = StageParams()
    b, fc, fs = friction_levels(1.0, p, effects, 0.01)
    assert (b, fc, fs) == pytest.approx((p.friction.viscous_v_per_m_s, p.friction.coulomb_v + 0.03,
                                         p.friction.stiction_v + 0.03))
    with pytest.raises(ConfigError, match="increasing"):
        FrictionMap((0.01, 0.0), (0.0, 0.0))
    with pytest.raises(ConfigError, match="one per knot"):
        FrictionMap((0.0, 0.01), (0.0,))
    with pytest.raises(ConfigError, match="given twice"):
        effects_from_list([{"kind": "friction_map", "knots_m": [0, 1], "coulomb_v": [0, 0]}] * 2)
