"""``experiment close-loop``'s text: each added law column by kind, term, parameter and unit."""
from arcdrive.clients.compose.table import format_close_loop
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.extensions_toml import to_dicts
from arcdrive.protocol.messages import BasisSpec

INDICES = {k: 1.0 for k in ("e_M_um", "e_F_um", "L2e_um", "L2u_V", "L2du_V", "c_u", "e_rest_um")}


def test_added_columns_are_named_with_their_unit():
    added = to_dicts((BasisSpec(EffectKind.FRICTION_MAP, Term.VISCOUS_MAP, -0.01, 0.01, -0.1, 0.1, 10.0),
                      BasisSpec(EffectKind.POSITION_SPRING, Term.POSITION, 0.0, 0.2, -0.6, 0.6, 5.0)))
    result = {"effects": [{"kind": "friction_map", "params": {"knots": 3, "knots_m": [0.0, 0.01, 0.02]},
                           "explained_fraction": 0.5, "p_value": 1e-9}],
              "added": added, "not_added": [], "before": INDICES | {"theta_within_bounds": True},
              "after": INDICES | {"theta_within_bounds": True}}
    text = format_close_loop(result)
    assert "friction_map viscous_map (-0.01) theta0 0.01 in [-0.1, 0.1] V*s/m, rate 10" in text
    assert "position_spring position theta0 0.2 in [-0.6, 0.6] V/m" in text
    assert "knots_m" not in text and "friction_map: knots=3;" in text
