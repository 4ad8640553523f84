"""Trajectories: limits respected, derivatives consistent, infeasible requests refused."""
import math

import numpy as np
import pytest

from arcdrive.protocol.errors import ArcdriveError, TrajectoryError
from arcdrive.service.trajectory import Move, MoveSequence, Sine, Stroke

FAST = (1.0, 12.0)
SLOW = (0.1, 2.0)


def _samples(traj, dt=1e-4):
    ts = np.arange(0.0, traj.duration_s, dt)
    s = [traj.sample(t) for t in ts]
    return ts, np.array([x.y_m for x in s]), np.array([x.v_mps for x in s]), np.array([x.a_mps2 for x in s]), \
        np.array([x.at_rest for x in s])


@pytest.mark.parametrize("v_max, a_max", [FAST, SLOW])
@pytest.mark.parametrize("span", [0.15, 0.002])          # trapezoid, and a triangle too short to cruise
def test_p2p_respects_limits_and_is_consistent(v_max, a_max, span):
    traj = MoveSequence(0.0, [Move(span, v_max, a_max, 0.3), Move(-span, v_max, a_max, 0.3)], 0.2, Stroke())
    ts, y, v, a, rest = _samples(traj)
    dt = ts[1] - ts[0]
    assert np.max(np.abs(v)) <= v_max * (1 + 1e-12)
    assert np.max(np.abs(a)) <= a_max * (1 + 1e-12)
    # y' is the derivative of y, y'' of y' (trapezoid integration, exact for these polynomials
    # except in the one interval around each acceleration switch)
    assert np.allclose(np.diff(y), 0.5 * (v[1:] + v[:-1]) * dt, atol=a_max * dt**2)
    assert np.allclose(np.diff(v), 0.5 * (a[1:] + a[:-1]) * dt, atol=a_max * dt)
    # position continuous at every segment boundary
    assert np.max(np.abs(np.diff(y))) <= v_max * dt * (1 + 1e-9)
    # at rest means exactly still, and the targets are reached
    assert np.all(v[rest] == 0.0) and np.all(a[rest] == 0.0)
    end = traj.sample(traj.duration_s)
    assert end.y_m == pytest.approx(-span) and end.at_rest
    assert np.max(y) == pytest.approx(span, abs=1e-9)


def test_p2p_move_time_matches_profile_formula():
    traj = MoveSequence(0.0, [Move(0.3, 1.0, 12.0, 0.0)], 0.0)
    # trapezoid: t = d / v + v / a
    assert traj.duration_s == pytest.approx(0.3 / 1.0 + 1.0 / 12.0)
    tri = MoveSequence(0.0, [Move(0.01, 1.0, 12.0, 0.0)], 0.0)
    assert tri.duration_s == pytest.approx(2 * math.sqrt(0.01 / 12.0))


def test_sine_starts_and_ends_at_rest_and_between_is_the_paper_sinusoid():
    traj = Sine(amplitude_m=0.05, omega_rad_s=4.0, offset_m=0.01, duration_s=5.0, ramp_s=1.0)
    for t in (0.0, 5.0):  # sin(4·5) ≠ 0: the end is at rest because the ramp says so
        s = traj.sample(t)
        assert (s.y_m, s.v_mps, s.a_mps2) == (0.01, 0.0, 0.0), t
    late = traj.sample(5.0 - 1e-3)
    assert abs(late.y_m - 0.01) < 1e-9 and abs(late.v_mps) < 1e-5 and abs(late.a_mps2) < 1e-2
    traj = Sine(amplitude_m=0.05, omega_rad_s=4.0, duration_s=5.0, ramp_s=1.0)
    for t in (1.0, 2.3, 4.0):
        s = traj.sample(t)
        assert s.y_m == pytest.approx(0.05 * math.sin(4 * t))
        assert s.v_mps == pytest.approx(0.2 * math.cos(4 * t))
        assert s.a_mps2 == pytest.approx(-0.8 * math.sin(4 * t))
    ts, y, v, a, rest = _samples(traj, 1e-5)
    dt = ts[1] - ts[0]
    assert np.allclose(np.gradient(y, dt)[1:-1], v[1:-1], atol=1e-6)
    assert np.allclose(np.gradient(v, dt)[1:-1], a[1:-1], atol=1e-4)
    assert not rest.any()


@pytest.mark.parametrize("make", [
    lambda: MoveSequence(0.0, [Move(float("nan"), 1.0, 1.0)]),
    lambda: MoveSequence(0.0, [Move(0.1, 0.0, 1.0)]),
    lambda: MoveSequence(0.0, [Move(0.1, 1.0, -2.0)]),
    lambda: MoveSequence(0.0, [Move(0.1, float("inf"), 1.0)]),
    lambda: MoveSequence(0.0, [Move(0.1, 1.0, 1.0, dwell_s=-1.0)]),
    lambda: MoveSequence(0.0, [Move(0.5, 1.0, 1.0)], stroke=Stroke()),
    lambda: MoveSequence(0.0, []),
    lambda: Sine(amplitude_m=0.3).checked(Stroke()),
    lambda: Sine(omega_rad_s=float("nan")),
    lambda: Sine(duration_s=0.0),
])
def test_infeasible_requests_raise_a_clear_error(make):
    with pytest.raises(TrajectoryError) as info:
        make()
    assert isinstance(info.value, ArcdriveError) and isinstance(info.value, ValueError)
    assert len(str(info.value)) > 20


def test_stroke_error_says_what_is_accepted():
    with pytest.raises(TrajectoryError, match=r"beyond the stroke \[-0.19, 0.19\]"):
        MoveSequence(0.0, [Move(0.25, 1.0, 1.0)], stroke=Stroke())
