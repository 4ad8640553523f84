"""Dcarc's step builds phi_d in one pass, with what depends only on the configuration computed
once, for speed; this holds it to the reference definition (regressor.phi_d) float for float."""
from __future__ import annotations

import random

from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.messages import BasisSpec
from arcdrive.service.law import extensions as ext
from arcdrive.service.law.dcarc import Dcarc, DcarcConfig
from arcdrive.service.law.regressor import phi_d
from arcdrive.service.trajectory.base import TrajectorySample


def _refs(n: int, seed: int = 3):
    rng = random.Random(seed)
    for _ in range(n):
        yield TrajectorySample(rng.uniform(0, 100), rng.uniform(-0.19, 0.19), rng.uniform(-2, 2),
                               rng.uniform(-50, 50), False)


def test_phi_is_the_regressor_of_eq_20_to_the_bit():
    law = Dcarc(DcarcConfig.dcarc1())
    c = law.config
    for ref in _refs(2000):
        assert law.phi(ref) == phi_d(ref.t_s, ref.y_m, ref.v_mps, ref.a_mps2, c.pitch_m,
                                     c.harmonics)


def test_extensions_enter_phi_after_the_regressor():
    spec = BasisSpec(EffectKind.TIME_PERIODIC, Term.SIN, 37.0, 0.01, -0.03, 0.03, 100.0)
    law = Dcarc(DcarcConfig.dcarc1(extensions=(spec,)))
    c = law.config
    for ref in _refs(200):
        assert law.phi(ref) == phi_d(ref.t_s, ref.y_m, ref.v_mps, ref.a_mps2, c.pitch_m,
                                     c.harmonics) + [-ext.phi_k(spec, ref.t_s, ref.y_m, ref.v_mps)]
