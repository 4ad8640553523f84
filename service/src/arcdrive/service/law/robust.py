"""The robust feedback u_s = -k_s' p of eq. (38). Its arithmetic is the drive's half of the
law, so it lives in the protocol (``arcdrive.protocol.can.horizon``), where a drive that closes
the feedback on its own position computes the very same numbers."""
from __future__ import annotations

import math

from arcdrive.protocol.can.horizon import RobustGains, error_terms, h_bound, ks_prime, robust_u

__all__ = ["RobustGains", "error_terms", "h_bound", "ks_prime", "norm", "robust_u"]


def norm(values: list[float]) -> float:
    return math.sqrt(sum(v * v for v in values))
