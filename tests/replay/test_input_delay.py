"""The twin's input_delay against hand calculations: a frictionless mass under a delayed step."""
from __future__ import annotations

import pytest

from arcdrive.protocol.errors import ConfigError
from arcdrive.twin import Effects, FrictionParams, InputDelay, RippleParams, StageParams, TwinOptions
from arcdrive.twin.config import load_twin_config
from arcdrive.twin.plant import advance, initial_state

T = 1e-3
M = 2.0   # V/(m/s²)
FREE = StageParams(M, FrictionParams(0.0, 0.0, 0.0), RippleParams(0.06, ()),
                   TwinOptions(sample_period_s=T, stroke_min_m=-10.0, stroke_max_m=10.0))


def _run(delay_s: float | None, u, n: int):
    effects = Effects(input_delay=None if delay_s is None else InputDelay(delay_s))
    s = initial_state()
    out = []
    for k in range(n):
        s = advance(s, u(k), FREE, effects)
        out.append(s)
    return out


@pytest.mark.parametrize("delay_s", [0.0, 0.4e-3, 1.0e-3, 2.7e-3])
def test_a_delayed_step_moves_the_mass_as_the_hand_calculation(delay_s):
    # u = 1 V from sample 0: the force acts from t = δ, so x(t) = (t − δ)² / (2M), v = (t − δ)/M
    states = _run(delay_s, lambda k: 1.0, 10)
    for k, s in enumerate(states, start=1):
        t = k * T
        tau = max(t - delay_s, 0.0)
        assert s.x_m == pytest.approx(tau * tau / (2 * M), abs=1e-15)
        assert s.v_mps == pytest.approx(tau / M, abs=1e-14)


def test_a_delayed_pulse_is_a_shifted_pulse():
    # one sample of 1 V at k = 2, delayed 0.25 T: impulse T/M from 2.25 T to 3.25 T
    delay = 0.25 * T
    states = _run(delay, lambda k: 1.0 if k == 2 else 0.0, 6)
    assert states[2].v_mps == pytest.approx(0.75 * T / M, abs=1e-15)   # end of sample 2
    assert states[3].v_mps == pytest.approx(T / M, abs=1e-15)
    # x at 6 T: moving since 2.25 T, ramped over one T, then coasting at T/M
    assert states[5].x_m == pytest.approx((T / M) * (6 * T - 3.25 * T) + (T / M) * T / 2, abs=1e-15)


def test_zero_delay_is_no_delay():
    u = lambda k: 0.3 * (k % 7) - 0.5  # noqa: E731
    a, b = _run(None, u, 40), _run(0.0, u, 40)
    assert [s.x_m for s in a] == [s.x_m for s in b]


def test_config_takes_one_input_delay_and_says_what_is_wrong():
    _, effects = load_twin_config({"effects": [{"kind": "input_delay", "delay_s": 0.0005}]})
    assert effects.input_delay == InputDelay(0.0005)
    with pytest.raises(ConfigError, match="input_delay given twice"):
        load_twin_config({"effects": [{"kind": "input_delay", "delay_s": 1e-4}] * 2})
    with pytest.raises(ConfigError, match=r"delay_s = -0.0001; a number in \[0.0, 1.0\] s"):
        load_twin_config({"effects": [{"kind": "input_delay", "delay_s": -1e-4}]})
