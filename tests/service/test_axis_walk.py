"""The CiA 402 walk of ``AxisCore`` to the cycle, from hand-built statuswords: the exact
controlword of every cycle on the way to OPERATION_ENABLED and back, the fault-reset walk
(rising edges of bit 7 for RESET_WINDOW_CYCLES cycles, then DRIVE_FAULT again), a statusword
that is no state, and the events each raises (time and text whole). Sans-IO, no drive."""
from __future__ import annotations

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.enums import ControlLaw, EventKind, Fault, MessageType, Reason
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.loop.axis import RESET_WINDOW_CYCLES, AxisCore

from axis_hand import EN, S, T, Hand, StubLaw, enabled, make, row

RESET, OFF = cia402.CW_FAULT_RESET, cia402.CW_DISABLE_VOLTAGE
DRIVE_FAULT_TEXT = "the drive reports FAULT"


def accepted(n, command, seq):
    return m.Event(n * T, EventKind.COMMAND_ACCEPTED, command=command, command_seq=seq)


def raised(n, fault, text):
    return m.Event(n * T, EventKind.FAULT_RAISED, faults=fault, text=text)


@pytest.mark.parametrize("lockstep", [True, False])
def test_enable_walks_shutdown_switch_on_enable_operation_and_force_starts_at_enabled(lockstep):
    law = StubLaw(u_v=0.25)
    hand = enabled(make(lockstep), law=law)
    assert [c.controlword for c in hand.sent] == [
        cia402.CW_SHUTDOWN | hand.mode,           # SWITCH_ON_DISABLED -> READY_TO_SWITCH_ON
        cia402.CW_SWITCH_ON | hand.mode,          # READY_TO_SWITCH_ON -> SWITCHED_ON, not 3+4
        cia402.CW_ENABLE_OPERATION | hand.mode,   # SWITCHED_ON -> OPERATION_ENABLED
        cia402.CW_ENABLE_OPERATION | hand.mode]   # stay enabled
    assert [c.u_v for c in hand.sent] == [0.0, 0.0, 0.0, 0.25]
    assert [c.seq for c in hand.sent] == [0, 1, 2, 3]
    assert hand.events() == {0: [accepted(0, MessageType.ENABLE, 1)]}
    assert law.resets == [0.0] and len(law.steps) == 1


def test_a_new_core_is_synchronous_not_ready_idle_and_has_nothing_to_report():
    cfg = make().cfg
    core = AxisCore(cfg, T)
    assert core.lockstep is False and core.state is S.NOT_READY and core.faults == Fault.NONE
    assert core.idle and core.stopped and not core.closed
    assert core.extensions == () and core.last_sample is None
    assert (core.missed, core.stale, core.late, core.saturated_cycles) == (0, 0, 0, 0)
    # the split exchange's counters (Status, bench-loop) and its state: none yet
    assert (core.held_low, core.restarted_segments, core.lost_samples,
            core.own_stop_samples) == (0, 0, 0, 0)
    assert core.split_rows == [] and not core.exchange_split
    assert (core.split_ok, core.split_every) == (False, 1)
    cmd = core.cycle(0, None)                 # nobody answered: disable voltage, no lockstep bit
    assert cmd == m.DriveCommand(0, OFF, 0.0)
    assert core.last_sample is None           # the first SYNC only latches (synchronous)


def test_the_first_lockstep_row_before_any_answer_says_it_holds_no_position():
    hand = Hand(make())
    hand.cycle(None)
    assert hand.rows == [m.TelemetrySample(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                                           F.FEEDBACK_STALE | F.NO_POSITION)]
    assert hand.sent == [m.DriveCommand(0, OFF | hand.mode, 0.0)]


def test_disable_drops_force_at_once_even_while_the_drive_still_reports_enabled():
    hand = enabled(make(), law=StubLaw(u_v=0.25))
    hand.cycle(EN, 0, [(m.Disable(), 2)])                    # cycle 4
    hand.cycle(EN, 0, [(m.SelectLaw(ControlLaw.PID), 3)])    # cycle 5: not yet disabled
    hand.cycle(S.SWITCH_ON_DISABLED, 0, [(m.SelectLaw(ControlLaw.PID), 4)])
    assert [(c.controlword, c.u_v) for c in hand.sent[4:]] == [(OFF | hand.mode, 0.0)] * 3
    assert hand.core.idle and not hand.core.closed
    [ev] = hand.ev(5)
    assert ev == m.Event(5 * T, EventKind.COMMAND_REJECTED, reason=Reason.NOT_ALLOWED_IN_STATE,
                         command=MessageType.SELECT_LAW, command_seq=3,
                         text="SelectLaw is accepted only while disabled")
    assert hand.ev(6) == [accepted(6, MessageType.SELECT_LAW, 4)] and hand.core.law is ControlLaw.PID


def test_select_law_is_refused_while_the_drive_is_still_walking_to_enabled():
    hand = Hand(make())
    hand.cycle(S.SWITCH_ON_DISABLED, 0, [(m.Enable(), 1)])
    hand.cycle(S.READY_TO_SWITCH_ON, 0, [(m.SelectLaw(ControlLaw.DCARC2), 2)])
    [ev] = hand.ev(1)
    assert (ev.kind, ev.reason, ev.text) == (EventKind.COMMAND_REJECTED, Reason.NOT_ALLOWED_IN_STATE,
                                             "SelectLaw is accepted only while disabled")
    assert hand.core.law is ControlLaw.DCARC1


def test_safe_stop_opens_the_loop_and_walks_to_disabled_from_the_next_cycle():
    hand = enabled(make(), law=StubLaw(u_v=0.25))
    assert not hand.core.idle and not hand.core.stopped
    hand.core.safe_stop()
    assert hand.core.idle
    cmd = hand.cycle(EN, 0)
    assert (cmd.controlword, cmd.u_v) == (OFF | hand.mode, 0.0)
    assert not hand.core.stopped                      # the drive still reports enabled
    hand.cycle(None)
    assert hand.core.stopped                          # unreachable counts as stopped
    hand.cycle(S.READY_TO_SWITCH_ON, 0)
    assert not hand.core.stopped
    hand.cycle(S.SWITCH_ON_DISABLED, 0)
    assert hand.core.stopped


@pytest.mark.parametrize("state", [S.NOT_READY, S.QUICK_STOP_ACTIVE])
def test_an_enabled_target_in_a_state_without_a_walk_disables_voltage_without_a_fault(state):
    hand = Hand(make())
    hand.cycle(state, 0, [(m.Enable(), 1)])
    hand.cycle(state, 0)
    assert [(c.controlword, c.u_v) for c in hand.sent] == [(OFF | hand.mode, 0.0)] * 2
    assert hand.core.faults == Fault.NONE and not hand.core.closed
    assert hand.core.stopped is (state is S.NOT_READY)


@pytest.mark.parametrize("state", [S.FAULT, S.FAULT_REACTION_ACTIVE])
def test_a_drive_found_faulted_raises_drive_fault_at_its_first_answer(state):
    hand = Hand(make())
    for _ in range(5):
        hand.cycle(None)                                   # no answer in cycles 0-4
    hand.cycle(state, 0)
    hand.cycle(state, 0)
    assert hand.events() == {5: [raised(5, Fault.DRIVE_FAULT, DRIVE_FAULT_TEXT)]}
    assert [c.controlword for c in hand.sent] == [OFF | hand.mode] * 7
    assert hand.core.state is S.FAULT and hand.core.stopped is (state is S.FAULT)
    assert hand.rows[5].flags == F.FAULT


def test_clear_fault_in_the_first_cycle_sends_the_reset_edge_at_once():
    """A drive found in FAULT at cycle 0, cleared in that same cycle: the first controlword
    ever sent is the rising edge of bit 7."""
    hand = Hand(make())
    hand.cycle(S.FAULT, 0, [(m.ClearFault(), 1)])
    assert hand.ev(0) == [raised(0, Fault.DRIVE_FAULT, DRIVE_FAULT_TEXT),
                          m.Event(0.0, EventKind.FAULT_CLEARED, faults=Fault.DRIVE_FAULT),
                          accepted(0, MessageType.CLEAR_FAULT, 1)]
    assert hand.sent[0].controlword == RESET | hand.mode
    hand.cycle(S.SWITCH_ON_DISABLED, 0)                    # the reset took
    assert hand.sent[1].controlword == OFF | hand.mode and hand.core.faults == Fault.NONE


@pytest.mark.parametrize("lockstep", [True, False])
def test_the_fault_reset_walk_pulses_bit_7_for_the_window_then_faults_again(lockstep):
    """ClearFault at cycle c while the drive stays in FAULT: bit 7 rises at c, c + 2, …; the
    drive gets RESET_WINDOW_CYCLES cycles, and at c + RESET_WINDOW_CYCLES its FAULT is a fault
    again."""
    hand = Hand(make(lockstep))
    hand.cycle(S.FAULT, 0)
    hand.cycle(S.FAULT, 0)
    c = hand.n
    hand.cycle(S.FAULT, 0, [(m.ClearFault(), 5)])
    for _ in range(RESET_WINDOW_CYCLES + 3):
        hand.cycle(S.FAULT, 0)
    assert hand.events() == {
        0: [raised(0, Fault.DRIVE_FAULT, DRIVE_FAULT_TEXT)],
        c: [m.Event(c * T, EventKind.FAULT_CLEARED, faults=Fault.DRIVE_FAULT),
            accepted(c, MessageType.CLEAR_FAULT, 5)],
        c + RESET_WINDOW_CYCLES: [raised(c + RESET_WINDOW_CYCLES, Fault.DRIVE_FAULT, DRIVE_FAULT_TEXT)]}
    cws = [cmd.controlword & ~hand.mode for cmd in hand.sent]
    assert cws[:c] == [OFF] * c
    assert cws[c:c + RESET_WINDOW_CYCLES] == [RESET, 0] * (RESET_WINDOW_CYCLES // 2)
    assert cws[c + RESET_WINDOW_CYCLES:] == [OFF] * 4
    assert all(cmd.controlword & hand.mode == hand.mode for cmd in hand.sent)


def test_a_window_that_ends_on_a_silent_cycle_sends_no_further_edge_and_the_next_answer_faults():
    hand = Hand(make())
    hand.cycle(S.FAULT, 0, [(m.ClearFault(), 1)])          # window from cycle 0
    for _ in range(RESET_WINDOW_CYCLES - 1):
        hand.cycle(S.FAULT, 0)
    hand.cycle(None)                                       # cycle 50: the window is spent
    hand.cycle(S.FAULT, 0)
    k = RESET_WINDOW_CYCLES
    assert [c.controlword & ~hand.mode for c in hand.sent[k - 2:]] == [RESET, 0, OFF, OFF]
    assert list(hand.events()) == [0, k + 1]
    assert hand.ev(k + 1) == [raised(k + 1, Fault.DRIVE_FAULT, DRIVE_FAULT_TEXT)]


def test_a_second_clear_fault_while_the_drive_is_still_faulted_names_the_drive_fault():
    """The core's own faults are clear, the drive's FAULT is not: the clear names DRIVE_FAULT
    and the window starts again from it."""
    hand = Hand(make())
    hand.cycle(S.FAULT, 0, [(m.ClearFault(), 1)])          # window from cycle 0
    for _ in range(9):
        hand.cycle(S.FAULT, 0)
    hand.cycle(S.FAULT, 0, [(m.ClearFault(), 2)])          # cycle 10: window again
    for _ in range(RESET_WINDOW_CYCLES + 1):
        hand.cycle(S.FAULT, 0)
    assert hand.ev(10) == [m.Event(10 * T, EventKind.FAULT_CLEARED, faults=Fault.DRIVE_FAULT),
                           accepted(10, MessageType.CLEAR_FAULT, 2)]
    k = 10 + RESET_WINDOW_CYCLES
    assert list(hand.events()) == [0, 10, k]
    assert hand.ev(k) == [raised(k, Fault.DRIVE_FAULT, DRIVE_FAULT_TEXT)]
    # the edge pattern runs on from the previous controlword: 0 at cycle 9, so bit 7 rises at 10
    assert [c.controlword & ~hand.mode for c in hand.sent[9:12]] == [0, RESET, 0]


def test_the_watchdog_counts_afresh_from_a_clear_fault_on_a_silent_cycle():
    hand = enabled(make(safety={"watchdog_s": 3 * T}), law=StubLaw())
    hand.cycle(EN, 0, [(m.EmergencyStop(), 2)])
    hand.cycle(None)
    hand.cycle(None)
    assert hand.core.missed == 2 and hand.core.stopped
    hand.cycle(None, commands=[(m.ClearFault(), 3)])       # cycle 7, no answer
    assert hand.core.missed == 0 and hand.core.faults == Fault.NONE
    hand.cycle(None)
    assert hand.core.missed == 1


def test_a_drive_that_left_fault_and_falls_back_into_it_faults_at_once():
    hand = Hand(make())
    hand.cycle(S.FAULT, 0, [(m.ClearFault(), 1)])
    hand.cycle(S.SWITCH_ON_DISABLED, 0)                    # the reset took: window closed
    hand.cycle(S.SWITCH_ON_DISABLED, 0)
    hand.cycle(S.FAULT, 0)                                 # cycle 3
    assert list(hand.events()) == [0, 3]
    assert hand.ev(3) == [raised(3, Fault.DRIVE_FAULT, DRIVE_FAULT_TEXT)]
    assert hand.sent[3].controlword == OFF | hand.mode


def test_a_statusword_that_is_no_state_is_a_drive_fault_naming_it_and_y_is_not_taken():
    hand = Hand(make())
    hand.cycle(S.SWITCH_ON_DISABLED, 1234)
    hand.cycle(None, fb=m.DriveFeedback(0, 0x0001, 5678))
    text = ("statusword 0x0001: bits 0-3, 5, 6 form no CiA 402 state; accepted patterns "
            "(mask/value): NOT_READY 0x4f/0x00, SWITCH_ON_DISABLED 0x4f/0x40, READY_TO_SWITCH_ON "
            "0x6f/0x21, SWITCHED_ON 0x6f/0x23, OPERATI")        # cut at 200 characters
    assert hand.events() == {1: [raised(1, Fault.DRIVE_FAULT, text)]}
    assert hand.core.y_m == row(0, y_um=1234).y_m and hand.core.drive_state is S.SWITCH_ON_DISABLED
    assert hand.core.missed == 0 and hand.core.armed
    assert hand.sent[1].controlword == OFF | hand.mode


def test_each_fault_is_raised_once_and_a_new_one_again():
    hand = enabled(make(), law=StubLaw())
    hand.cycle(EN, 0, [(m.EmergencyStop(), 2), (m.EmergencyStop(), 3)])
    hand.cycle(EN, 0, [(m.EmergencyStop(), 4)])
    assert hand.ev(4) == [raised(4, Fault.EMERGENCY_STOP, "emergency stop"),
                          accepted(4, MessageType.EMERGENCY_STOP, 2),
                          accepted(4, MessageType.EMERGENCY_STOP, 3)]
    assert hand.ev(5) == [accepted(5, MessageType.EMERGENCY_STOP, 4)]
    hand.cycle(EN, 250_000)                                 # 0.25 m: beyond the soft stroke
    assert hand.ev(6) == [raised(6, Fault.STROKE_LIMIT, "y = 0.25 m is outside the soft stroke "
                                                        "[-0.19, 0.19] m")]
    assert hand.core.faults == Fault.EMERGENCY_STOP | Fault.STROKE_LIMIT
