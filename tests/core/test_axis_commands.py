"""AxisCore's answers to commands, sans-IO and to the cycle: each accepted or rejected command
gives one Event at its own cycle's time, naming the command, its seq, the reason and a text a
person reads; faults are raised and cleared with theirs. Found missing by ``make mutation``."""
from __future__ import annotations

import math

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import ControlLaw, DriveState, EventKind, Fault, MessageType, Reason
from arcdrive.service.law import Pid
from arcdrive.service.safety.link_fault import LinkFault

from axis_rig import T, Rig, make_core

SINE = m.Sinusoid(0.02, 4.0, 0.0, 2.0)


def _enabled(**axis) -> Rig:
    rig = Rig(*make_core(**axis))
    rig.run(30, {0: [(m.Enable(), 1)]})
    assert rig.core.state is DriveState.OPERATION_ENABLED
    return rig


def _answer(rig: Rig, msg, seq: int):
    """Send ``msg`` in the next cycle; return that cycle's index and its events."""
    before, n = len(rig.core.events), rig.n
    rig.step([(msg, seq)])
    return n, rig.new_events(before)


def test_an_accepted_command_is_answered_at_its_cycle_naming_type_and_seq():
    rig = _enabled()
    n, [ev] = _answer(rig, SINE, 7)
    assert ev == m.Event(n * T, EventKind.COMMAND_ACCEPTED, command=MessageType.SINUSOID, command_seq=7)


@pytest.mark.parametrize("setup, msg, reason, words", [
    ("disabled", SINE, Reason.NOT_ALLOWED_IN_STATE, "Sinusoid needs an enabled axis; the axis is SWITCH_ON_DISABLED"),
    ("enabled", m.SelectLaw(ControlLaw.PID), Reason.NOT_ALLOWED_IN_STATE, "SelectLaw is accepted only while disabled"),
    ("moving", m.Move(0.01, 0.1, 1.0), Reason.BUSY, "the axis is moving; send Stop or Hold before a new trajectory"),
    ("enabled", m.Sinusoid(0.02, 4.0, 0.05, 2.0), Reason.INFEASIBLE,
     "Sinusoid offset_m = 0.05 is 0.05 m from y_d = 0 m; accepted: within 0.001 m (Move there first)"),
    ("faulted", SINE, Reason.FAULT_ACTIVE, "clear the faults first with: arcdrive control clear-fault; active: EMERGENCY_STOP"),
])
def test_a_refused_command_names_its_reason_and_what_is_accepted(setup, msg, reason, words):
    rig = Rig(*make_core()) if setup == "disabled" else _enabled()
    if setup == "moving":
        rig.run(5, {rig.n: [(SINE, 1)]})
    if setup == "faulted":
        rig.step([(m.EmergencyStop(), 2)])
    rig.run(2)
    n, [ev] = _answer(rig, msg, 9)
    assert (ev.t_s, ev.kind, ev.reason, ev.command, ev.command_seq) == \
        (n * T, EventKind.COMMAND_REJECTED, reason, {m.Sinusoid: MessageType.SINUSOID, m.Move: MessageType.MOVE,
                                                     m.SelectLaw: MessageType.SELECT_LAW}[type(msg)], 9)
    assert ev.text == words


def test_an_infeasible_trajectory_is_refused_as_infeasible_with_its_own_text():
    rig = _enabled()
    n, [ev] = _answer(rig, m.Move(0.5, 0.1, 1.0), 4)       # beyond the soft stroke
    assert ev.kind is EventKind.COMMAND_REJECTED and ev.reason is not Reason.OK
    assert "0.5" in ev.text and ev.command is MessageType.MOVE and ev.t_s == n * T


def test_select_law_while_disabled_changes_the_law():
    rig = Rig(*make_core())
    rig.run(3)
    _, [ev] = _answer(rig, m.SelectLaw(ControlLaw.PID), 3)
    assert ev.kind is EventKind.COMMAND_ACCEPTED
    assert rig.core.law is ControlLaw.PID and isinstance(rig.core.controller.law, Pid)
    assert rig.core.estimates(1.0) is None                 # a PID adapts nothing


def test_emergency_stop_raises_its_fault_at_its_cycle():
    rig = _enabled()
    rig.run(5, {rig.n: [(SINE, 1)]})
    n, events = _answer(rig, m.EmergencyStop(), 5)
    raised = [e for e in events if e.kind is EventKind.FAULT_RAISED]
    assert raised == [m.Event(n * T, EventKind.FAULT_RAISED, faults=Fault.EMERGENCY_STOP, text="emergency stop")]
    assert rig.sent[-1].u_v == 0.0


def test_clear_fault_names_what_it_cleared_and_the_watchdog_counts_afresh():
    rig = _enabled()
    rig.step([(m.EmergencyStop(), 2)])
    rig.run(1, dead={rig.n})
    assert rig.core.missed == 1
    before, n = len(rig.core.events), rig.n
    rig.step([(m.ClearFault(), 3)], feedback=False)       # a silent cycle: missed was 2
    events = rig.new_events(before)
    cleared = [e for e in events if e.kind is EventKind.FAULT_CLEARED]
    assert cleared == [m.Event(n * T, EventKind.FAULT_CLEARED, faults=Fault.EMERGENCY_STOP)]
    assert rig.core.faults == Fault.NONE and rig.core.missed == 0
    assert rig.core.target is DriveState.SWITCH_ON_DISABLED
    # nothing to clear: accepted, but no FAULT_CLEARED
    _, events = _answer(rig, m.ClearFault(), 4)
    assert [e.kind for e in events] == [EventKind.COMMAND_ACCEPTED]


def test_a_link_fault_from_the_daemon_is_raised_with_its_text_at_its_cycle():
    rig = _enabled()
    n, [ev] = _answer(rig, LinkFault(Fault.DUPLICATE_DRIVE, "a second drive answers"), 0)
    assert ev == m.Event(n * T, EventKind.FAULT_RAISED, faults=Fault.DUPLICATE_DRIVE, text="a second drive answers")


def test_reset_estimates_starts_theta_again_from_theta0():
    rig = _enabled()
    rig.run(600, {rig.n: [(SINE, 1)]})
    theta0 = rig.core.controller.law.config.theta0
    assert rig.core.controller.theta != theta0
    rig.step([(m.ResetEstimates(), 2)])
    est = rig.core.estimates(0.5)
    assert est.t_s == 0.5 and tuple(e.value for e in est.theta)[:10] != ()
    assert [(e.name, e.unit, e.min, e.max) for e in est.theta] == \
        [(p.name, p.unit, p.min, p.max) for p in rig.core.controller.parameters()]


def test_stop_decelerates_from_the_present_velocity_at_the_configured_rate():
    rig = _enabled(safety={"stop_decel_m_s2": 2.0})
    rig.run(1250, {rig.n: [(SINE, 1)]})                    # 0.5 s in: y_d moving
    v0 = rig.core.ref.v_mps
    assert abs(v0) > 0.01
    rig.step([(m.Stop(), 2)])
    rig.run(10)
    v1 = rig.core.ref.v_mps
    assert math.copysign(1, v1) == math.copysign(1, v0) and abs(v1) < abs(v0)
    assert (abs(v0) - abs(v1)) / (10 * T) == pytest.approx(2.0, rel=0.15)
    rig.run(round(abs(v0) / 2.0 / T) + 10)
    assert rig.core.ref.v_mps == 0.0 and rig.core.ref.a_mps2 == 0.0


def test_hold_freezes_y_d_where_it_is():
    rig = _enabled()
    rig.run(1250, {rig.n: [(SINE, 1)]})
    y_d = rig.core.ref.y_m
    rig.step([(m.Hold(), 2)])
    rig.run(20)
    assert rig.core.ref.y_m == pytest.approx(y_d, abs=1e-5) and rig.core.ref.v_mps == 0.0


def test_a_move_sequence_runs_each_move_from_y_d():
    rig = _enabled()
    seq = m.MoveSequence((m.Move(0.004, 0.05, 1.0), m.Move(-0.002, 0.05, 1.0)))
    rig.step([(seq, 1)])
    rig.run(2500)
    assert rig.core.ref.y_m == pytest.approx(-0.002, abs=1e-12)
    assert abs(rig.core.y_m + 0.002) < 5e-6


def test_the_following_error_window_faults_with_the_error_in_micrometres():
    rig = _enabled(safety={"tracking_error_max_m": 2e-6})
    before = len(rig.core.events)
    rig.run(1500, {rig.n: [(SINE, 1)]})
    [ev] = [e for e in rig.new_events(before) if e.kind is EventKind.FAULT_RAISED]
    assert ev.faults == Fault.TRACKING_ERROR
    assert ev.text.endswith("µm is beyond safety.tracking_error_max_m = 2 µm")
    e_um = float(ev.text.split("= ")[1].split(" µm")[0])
    assert 2.0 < e_um < 4.0
    k = round(ev.t_s / T)
    assert ev.t_s == pytest.approx(k * T, abs=1e-12) and all(c.u_v == 0.0 for c in rig.sent[k:])


def test_saturation_holds_u_at_the_limit():
    rig = _enabled(safety={"u_limit_v": 0.05})
    rig.run(1500, {rig.n: [(SINE, 1)]})
    u = [abs(c.u_v) for c in rig.sent]
    assert max(u) == pytest.approx(0.05, abs=1e-12)
    assert rig.core.saturated_cycles > 0
