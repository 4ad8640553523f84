"""The y_d that ``AxisCore`` builds from each trajectory command, to the cycle, against hand
values: where a Move, a MoveSequence (with its dwells), a Sinusoid (with the configured ramp),
a Stop and a Hold start and run, when the axis counts as moving, the Sinusoid's start
tolerance at its bound, and the texts of the refusals. Sans-IO: hand-built rows that stand
still at a position of the test's choosing, a stand-in law (a wide following-error window, so
y_d may run away from y)."""
from __future__ import annotations

import math

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import EventKind, Fault, MessageType, Reason
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.safety.link_fault import LinkFault

from axis_hand import EN, S, T, Hand, StubLaw, enabled, make, row

ACTIVE = F.ENABLED | F.TRAJECTORY_ACTIVE
WIDE = {"tracking_error_max_m": 0.5}
MOVING_TEXT = "the axis is moving; send Stop or Hold before a new trajectory"


def tracked(y_um: int = 0, **axis) -> Hand:
    safety = {**WIDE, **axis.pop("safety", {})}
    return enabled(make(safety=safety, **axis), y_um=y_um, law=StubLaw())


def answer(hand: Hand, msg, seq: int, y_um: int = 0) -> m.Event:
    n = hand.n
    hand.cycle(EN, y_um, [(msg, seq)])
    [ev] = hand.ev(n)
    return ev


def run(hand: Hand, until: int, y_um: int = 0) -> None:
    while hand.n < until:
        hand.cycle(EN, y_um)


def y_d(hand: Hand, n: int) -> float:
    return hand.rows[n].y_d_m


def test_a_move_starts_from_y_d_not_from_the_measured_y_and_runs_its_profile():
    """Move 0.4 mm at a_max 1 m/s² (v_max 0.1 not reached): a triangle of 2 x 0.02 s, y_d =
    t²/2 for 0.02 s, then the mirror; it starts at cycle 5, where it is taken."""
    hand = tracked()
    hand.cycle(EN, 7)                               # cycle 4: y 7 µm off the held y_d = 0
    ev = answer(hand, m.Move(0.0004, 0.1, 1.0, 0.0), 3, y_um=7)
    assert ev == m.Event(5 * T, EventKind.COMMAND_ACCEPTED, command=MessageType.MOVE, command_seq=3)
    run(hand, 120, y_um=7)
    assert y_d(hand, 5) == 0.0
    assert y_d(hand, 5 + 25) == pytest.approx(0.5 * 0.01 ** 2, abs=1e-15)
    assert y_d(hand, 5 + 50) == pytest.approx(0.0002, abs=1e-15)
    assert y_d(hand, 5 + 75) == pytest.approx(0.0004 - 0.5 * 0.01 ** 2, abs=1e-15)
    assert y_d(hand, 5 + 100) == 0.0004
    assert [r.flags for r in hand.rows[4:]] == [F.ENABLED] + [ACTIVE] * 100 + [F.ENABLED] * 15
    assert all(r.y_m == row(0, y_um=7).y_m for r in hand.rows[4:])


def test_a_move_sequence_dwells_between_its_moves():
    """0.4 mm out (0.04 s), 0.02 s dwell, back (0.04 s): the way back starts at 0.06 s."""
    hand = tracked()
    seq = m.MoveSequence((m.Move(0.0004, 0.1, 1.0, 0.02), m.Move(0.0, 0.1, 1.0, 0.0)))
    answer(hand, seq, 1)                            # cycle 4 starts it
    run(hand, 4 + 260)
    assert y_d(hand, 4 + 100) == pytest.approx(0.0004, abs=1e-15)   # 0.04 s: arrived
    assert y_d(hand, 4 + 149) == 0.0004             # still dwelling at 0.0596 s
    assert y_d(hand, 4 + 175) == pytest.approx(0.0004 - 0.5 * 0.01 ** 2, abs=1e-15)
    assert y_d(hand, 4 + 250) == 0.0
    assert hand.rows[4 + 249].flags == ACTIVE and hand.rows[4 + 250].flags == F.ENABLED


def test_a_sinusoid_uses_the_configured_ramp_and_the_law_gets_loop_time():
    """sine_ramp_s = 0.1: from 0.1 s to duration - 0.1 s y_d is the bare A sin(ωt)."""
    hand = tracked(motion={"sine_ramp_s": 0.1})
    answer(hand, m.Sinusoid(0.0002, 10.0, 0.0, 0.5), 1)     # starts at cycle 4
    run(hand, 4 + 501)
    for k in (250, 400, 500):
        assert y_d(hand, 4 + k) == pytest.approx(0.0002 * math.sin(10.0 * k * T), abs=1e-15)
    # the ramp: y_d(0.05 s) = A s(1/2) sin(0.5) with s(1/2) = 1/2 (quintic smoothstep)
    assert y_d(hand, 4 + 125) == pytest.approx(0.0002 * 0.5 * math.sin(0.5), abs=1e-15)
    steps = hand.core.controller.steps
    assert [s[1].t_s for s in steps[-3:]] == [n * T for n in range(hand.n - 3, hand.n)]


@pytest.mark.parametrize("offset_m, accepted", [(0.001, True), (-0.001, True), (0.0011, False)])
def test_a_sinusoid_may_start_exactly_start_tolerance_away_from_y_d(offset_m, accepted):
    hand = tracked()
    ev = answer(hand, m.Sinusoid(0.0001, 10.0, offset_m, 0.5), 2)
    if accepted:
        assert ev.kind is EventKind.COMMAND_ACCEPTED
        return
    assert ev == m.Event(4 * T, EventKind.COMMAND_REJECTED, reason=Reason.INFEASIBLE,
                         command=MessageType.SINUSOID, command_seq=2,
                         text="Sinusoid offset_m = 0.0011 is 0.0011 m from y_d = 0 m; accepted: "
                              "within 0.001 m (Move there first)")


def test_the_start_tolerance_is_measured_from_y_d_where_it_is():
    hand = tracked(y_um=800)                        # held at y_d = 0.8 mm
    ev = answer(hand, m.Sinusoid(0.0001, 10.0, 0.0025, 0.5), 2, y_um=800)
    assert ev.text == ("Sinusoid offset_m = 0.0025 is 0.0017 m from y_d = 0.0008 m; accepted: "
                       "within 0.001 m (Move there first)")
    assert answer(hand, m.Sinusoid(0.0001, 10.0, 0.0008, 0.5), 3, y_um=800).kind is \
        EventKind.COMMAND_ACCEPTED


def test_the_axis_is_moving_while_y_d_accelerates_from_rest_or_cruises():
    """Move 10 mm at v_max 0.05, a_max 1: 0.05 s of acceleration, then cruise at 0.05 m/s."""
    hand = tracked()
    answer(hand, m.Move(0.01, 0.05, 1.0, 0.0), 1)   # cycle 4: y_d at rest, a = 1 m/s²
    assert (hand.core.ref.v_mps, hand.core.ref.a_mps2) == (0.0, 1.0)
    ev = answer(hand, m.Move(0.0, 0.05, 1.0), 2)    # cycle 5
    assert (ev.kind, ev.reason, ev.text) == (EventKind.COMMAND_REJECTED, Reason.BUSY, MOVING_TEXT)
    run(hand, 4 + 200)
    assert (hand.core.ref.v_mps, hand.core.ref.a_mps2) == (pytest.approx(0.05, abs=1e-15), 0.0)
    ev = answer(hand, m.Sinusoid(0.0001, 10.0, 0.0, 0.5), 3)
    assert (ev.kind, ev.reason, ev.text) == (EventKind.COMMAND_REJECTED, Reason.BUSY, MOVING_TEXT)


def test_stop_decelerates_from_y_d_and_its_velocity_at_the_configured_rate():
    hand = tracked(safety={"stop_decel_m_s2": 2.0})
    answer(hand, m.Move(0.01, 0.05, 1.0, 0.0), 1)
    run(hand, 4 + 200)                              # cruising at 0.05 m/s
    y0, v0 = hand.core.ref.y_m, hand.core.ref.v_mps
    s = hand.n
    assert answer(hand, m.Stop(), 2).kind is EventKind.COMMAND_ACCEPTED
    run(hand, s + 80)
    t = 25 * T
    assert y_d(hand, s) == y0
    assert y_d(hand, s + 25) == pytest.approx(y0 + v0 * t - 0.5 * 2.0 * t * t, abs=1e-15)
    assert y_d(hand, s + 70) == pytest.approx(y0 + v0 ** 2 / (2 * 2.0), abs=1e-15)
    # 0.025 s to rest: 62.5 cycles, active through the 63rd
    assert [r.flags for r in hand.rows[s:s + 65]] == [ACTIVE] * 63 + [F.ENABLED] * 2


def test_stop_and_hold_before_the_loop_closes_hold_the_measured_position():
    for msg in (m.Stop(), m.Hold()):
        hand = Hand(make(safety=WIDE))
        hand.core.controller = StubLaw()
        hand.cycle(S.SWITCH_ON_DISABLED, 5, [(m.Enable(), 1)])
        hand.cycle(S.READY_TO_SWITCH_ON, 5, [(msg, 2)])
        hand.cycle(S.SWITCHED_ON, 5)
        for _ in range(30):
            hand.cycle(EN, 5)
        # before the loop closes the row's y_d is the measured y (e = 0); after, the hold's
        assert {(r.y_d_m, r.e_m) for r in hand.rows} == {(row(0, y_um=5).y_m, 0.0)}
        assert hand.core.ref.v_mps == 0.0


def test_hold_freezes_y_d_where_the_previous_cycle_left_it():
    hand = tracked()
    answer(hand, m.Move(0.0004, 0.1, 1.0, 0.0), 1)
    run(hand, 4 + 30)
    held = y_d(hand, hand.n - 1)
    h = hand.n
    assert answer(hand, m.Hold(), 2).kind is EventKind.COMMAND_ACCEPTED
    run(hand, h + 10)
    assert {r.y_d_m for r in hand.rows[h:]} == {held} and held == pytest.approx(0.5 * (29 * T) ** 2)
    assert all(r.flags == F.ENABLED for r in hand.rows[h:])


def test_a_move_after_disable_and_enable_starts_from_y_not_from_the_old_moving_y_d():
    hand = tracked()
    answer(hand, m.Move(0.01, 0.05, 1.0, 0.0), 1)
    run(hand, 100)
    hand.cycle(EN, 0, [(m.Disable(), 2)])                    # cycle 100, y_d moving
    hand.cycle(S.SWITCH_ON_DISABLED, 300, [(m.Enable(), 3), (m.Move(0.002, 0.05, 1.0), 4)])
    assert [e.kind for e in hand.ev(101)] == [EventKind.COMMAND_ACCEPTED] * 2
    hand.cycle(S.READY_TO_SWITCH_ON, 300)
    hand.cycle(S.SWITCHED_ON, 300)
    hand.cycle(EN, 300)                                      # cycle 104: closes, the move starts
    assert y_d(hand, 104) == row(0, y_um=300).y_m
    assert hand.rows[104].flags == ACTIVE


def test_a_stop_near_the_stroke_brakes_harder_and_ends_inside_it():
    """Stop cruising at 0.05 m/s 7.3 mm before the 10 mm stroke, with stop_decel 0.1 m/s²:
    at 0.1 it would end 12.5 mm further, beyond the stroke; it brakes at v²/(2·room) ≈ 0.17
    m/s² instead (within a_max) and ends on the stroke's edge, from where the next move is
    accepted."""
    hand = tracked(safety={"stroke_min_m": -0.01, "stroke_max_m": 0.01, "stop_decel_m_s2": 0.1})
    answer(hand, m.Move(0.01, 0.05, 1.0, 0.0), 1)
    run(hand, 4 + 200)
    y0, v0 = hand.core.ref.y_m, hand.core.ref.v_mps
    assert 0.0025 < y0 < 0.003 and v0 == pytest.approx(0.05, abs=1e-15)   # cruising
    assert y0 + v0 ** 2 / (2 * 0.1) > 0.015               # at 0.1 m/s² it would end beyond
    s = hand.n
    answer(hand, m.Stop(), 2)
    run(hand, s + 800)                                    # 0.29 s to rest: 727 cycles
    decel = v0 ** 2 / (2 * (0.01 - y0))
    t = 100 * T
    assert y_d(hand, s) == y0
    assert y_d(hand, s + 100) == pytest.approx(y0 + v0 * t - 0.5 * decel * t * t, abs=1e-12)
    assert hand.core.ref.y_m == pytest.approx(0.01, abs=1e-12)
    ev = answer(hand, m.Move(0.0, 0.1, 1.0), 3)
    assert (ev.kind, ev.command_seq) == (EventKind.COMMAND_ACCEPTED, 3)


def test_a_move_beyond_the_stroke_is_refused_out_of_stroke_and_the_hold_goes_on():
    hand = tracked(safety={"stroke_min_m": -0.01, "stroke_max_m": 0.01})
    ev = answer(hand, m.MoveSequence((m.Move(0.005, 0.1, 1.0), m.Move(0.0125, 0.1, 1.0))), 1)
    assert (ev.kind, ev.reason, ev.command, ev.command_seq) == \
        (EventKind.COMMAND_REJECTED, Reason.OUT_OF_STROKE, MessageType.MOVE_SEQUENCE, 1)
    assert ev.text == ("MoveSequence moves[1] target spans [0.0125, 0.0125] m, beyond the soft "
                       "stroke [-0.01, 0.01] m")
    assert hand.core.ref.y_m == 0.0 and hand.core.ref.v_mps == 0.0      # still holding


@pytest.mark.parametrize("y_d, v, expected", [
    (0.0, 0.0, 5.0),              # at rest: the configured rate
    (0.0, 1.0, 5.0),              # 0.1 m needed, 0.19 m of room: the configured rate
    (0.0, -1.0, 5.0),
    (0.14, 1.0, 10.0),            # 0.05 m of room: 1²/(2·0.05) = 10 m/s²
    (-0.14, -1.0, 10.0),          # the same towards the lower end
    (-0.14, 1.0, 5.0),            # moving away from the near end: 0.33 m of room ahead
    (0.18, 2.0, 50.0),            # 2²/(2·0.01) = 200, capped at a_max = 50
    (0.19, 0.5, 50.0),            # no room left: a_max
    (0.2, 0.5, 50.0),             # beyond the edge: a_max
])
def test_the_stop_deceleration_by_hand(y_d, v, expected):
    from arcdrive.service.loop.axis import stop_decel_m_s2
    from arcdrive.service.trajectory import Stroke

    class Safety:
        stop_decel_m_s2, a_max_m_s2 = 5.0, 50.0
    assert stop_decel_m_s2(y_d, v, Stroke(-0.19, 0.19), Safety) == pytest.approx(expected, rel=1e-12)


def test_a_stop_never_brakes_softer_than_configured_even_above_a_max():
    from arcdrive.service.loop.axis import stop_decel_m_s2
    from arcdrive.service.trajectory import Stroke

    class Safety:
        stop_decel_m_s2, a_max_m_s2 = 8.0, 4.0
    assert stop_decel_m_s2(0.18, 1.0, Stroke(-0.19, 0.19), Safety) == 8.0


def test_texts_are_cut_at_200_characters():
    hand = tracked()
    every = Fault(sum(int(f) for f in Fault))
    ev = answer(hand, LinkFault(every, "x" * 150 + "y" * 100), 0)
    assert ev == m.Event(4 * T, EventKind.FAULT_RAISED, faults=every, text="x" * 150 + "y" * 50)
    ev = answer(hand, m.Move(0.001, 0.1, 1.0), 5)
    assert ev.reason is Reason.FAULT_ACTIVE
    assert ev.text == ("clear the faults first with: arcdrive control clear-fault; active: "
                       "FEEDBACK_WATCHDOG, STROKE_LIMIT, SATURATION, NON_FINITE_INPUT, EMERGENCY_STOP, "
                       "DRIVE_FAULT, OVERRUN, TRACKING_ERROR, ESTIMATE_DIVERGE")


@pytest.mark.parametrize("msg, state", [(m.Hold(), S.SWITCH_ON_DISABLED), (m.Move(0.001, 0.1, 1.0), None),
                                        (m.Stop(), S.SWITCHED_ON)])
def test_a_trajectory_for_an_axis_not_enabled_is_refused_naming_its_state(msg, state):
    hand = Hand(make())
    hand.cycle(state, 0)
    hand.cycle(state, 0, [(msg, 8)])
    name = type(msg).__name__
    assert hand.events() == {1: [m.Event(T, EventKind.COMMAND_REJECTED, reason=Reason.NOT_ALLOWED_IN_STATE,
                                         command=MessageType[name.upper()], command_seq=8,
                                         text=f"{name} needs an enabled axis; the axis is "
                                              f"{(state or S.NOT_READY).name}")]}
