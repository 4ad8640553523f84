"""What a control law returns each sample."""
from __future__ import annotations

from typing import NamedTuple


class Command(NamedTuple):
    u_V: float          # the control input to apply
    e_m: float          # tracking error e = y - y_d (eq. 12)
    p_mps: float        # p = e' + k1 e (eq. 12); for PID the measured e'
    u_a_V: float        # model compensation (DCARC u_a of eq. 20; PID feedforward)
    u_s_V: float        # feedback part (DCARC u_s of eq. 38; PID's PID terms)
    h_V: float = 0.0    # DCARC: the bound h of eq. (38) u_s was computed with


class Parameter(NamedTuple):
    """One parameter a law exposes (``law.parameters(state)``): θ̂_i and its projection bounds."""

    name: str
    unit: str
    value: float
    min: float
    max: float
