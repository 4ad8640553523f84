"""θ of the twin in the law's order (PAPER_THETA): what the estimates should converge to.

Composition is the one place that knows both the stage's parameters and the law's θ, so the
monitor's "true" lines come from here. Only what the stage states plainly is given: M, B,
f_c as A_f, the 1st/3rd/5th ripple harmonics at the law's pitch, and d_n = 0 where the stage
has no undeclared effect or disturbance. Stiction (f_s > f_c) makes the best A_f differ a
little from f_c; the line is the stage's own f_c.
"""
from __future__ import annotations

from arcdrive.twin.params import StageParams

PITCH_M = 0.06  # the law's P; another pitch states no ripple truth


def true_theta(params: StageParams, undeclared_effects: bool = False,
               pitch_m: float = PITCH_M) -> dict[str, float]:
    truth = {"M": params.mass_v_per_m_s2, "B": params.friction.viscous_v_per_m_s,
             "A_f": params.friction.coulomb_v}
    if abs(params.ripple.pitch_m - pitch_m) < 1e-12:
        by_order = {k: (a, b) for k, a, b in params.ripple.harmonics}
        if set(by_order) <= {1, 3, 5}:
            for k in (1, 3, 5):
                a, b = by_order.get(k, (0.0, 0.0))
                truth[f"A_r{k}s"], truth[f"A_r{k}c"] = a, b
    if not undeclared_effects:
        truth["d_n"] = 0.0
    return truth
