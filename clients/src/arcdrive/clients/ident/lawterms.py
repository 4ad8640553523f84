"""What each family's ``basis()`` shares: an accepted effect's column as a law extension
(``arcdrive.protocol`` BasisSpec) with its projection box and adaptation rate.

* θ0 = the fitted coefficient (the analyzer fits u = Φθ + Σ θ_k φ_k, exactly the force a law
  extension adds to u_a);
* box = ±margin × scale, scale the effect's amplitude (a sin/cos pair) or |θ_k|;
* rate Γ_k = 500 (box / 0.14 V) (0.5 / mean φ_k²): the paper's ripple weights adapt at 500
  inside a 0.14 V box with mean φ² = 1/2 (eq. 34, Sec. 5.3), and this keeps the normalised
  adaptation speed of every extension the same; at most MAX_RATE.
"""
from __future__ import annotations

import numpy as np

from arcdrive.protocol.effects import EffectKind, Term, kind_named
from arcdrive.protocol.messages import BasisSpec

MARGIN = 3.0
RIPPLE_RATE = 500.0        # Γ of the paper's ripple weights (Sec. 5.3)
RIPPLE_BOX_V = 0.14        # their projection box width, eq. (34)
MAX_RATE = 1e5


def law_column(kind: str, term: Term, parameter: float, theta: float, scale: float,
               phi: np.ndarray, margin: float = MARGIN) -> BasisSpec:
    """One BasisSpec; ``phi``: the column's values over the record (for the rate)."""
    bound = margin * abs(scale) or 1e-9
    box = 2.0 * bound
    mean_sq = float(np.mean(np.square(phi))) or 1.0
    rate = min(RIPPLE_RATE * (box / RIPPLE_BOX_V) * (0.5 / mean_sq), MAX_RATE)
    return BasisSpec(kind_named(kind), term, float(parameter), float(np.clip(theta, -bound, bound)),
                     -bound, bound, float(rate))


__all__ = ["EffectKind", "MARGIN", "Term", "law_column"]
