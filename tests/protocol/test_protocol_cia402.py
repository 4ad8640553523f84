"""CiA 402 state machine helpers against the standard's state coding and transitions."""
import pytest

from arcdrive.protocol.can import cia402 as c
from arcdrive.protocol.enums import DriveState as S
from arcdrive.protocol.errors import CommandRejected, InconsistentFields

# statusword low byte per state, CiA 402-2 (voltage enabled, quick stop bit as drives report)
CODING = {S.NOT_READY: 0x00, S.SWITCH_ON_DISABLED: 0x70, S.READY_TO_SWITCH_ON: 0x31,
          S.SWITCHED_ON: 0x33, S.OPERATION_ENABLED: 0x37, S.QUICK_STOP_ACTIVE: 0x17,
          S.FAULT_REACTION_ACTIVE: 0x1F, S.FAULT: 0x38}


@pytest.mark.parametrize("state", list(S))
def test_statusword_and_back(state):
    sw = c.statusword(state, remote=False)
    assert sw & 0xFF == CODING[state]
    assert c.state_of(sw) is state
    assert c.state_of(sw | c.SW_REMOTE | c.SW_TARGET_REACHED | c.SW_WARNING) is state


def test_statusword_without_a_state_is_rejected():
    with pytest.raises(InconsistentFields, match="0x0005"):
        c.state_of(0x0005)


@pytest.mark.parametrize("cw, command", [
    (0x0000, c.Command.DISABLE_VOLTAGE), (0x0002, c.Command.QUICK_STOP),
    (0x0006, c.Command.SHUTDOWN), (0x0007, c.Command.SWITCH_ON),
    (0x000F, c.Command.ENABLE_OPERATION), (0x000B, c.Command.QUICK_STOP),
    (0x0080, c.Command.FAULT_RESET), (0x010F, c.Command.ENABLE_OPERATION),
])
def test_command_of(cw, command):
    assert c.command_of(cw) is command


def test_fault_reset_acts_on_the_rising_edge_only():
    assert c.next_state(S.FAULT, c.CW_FAULT_RESET, previous_controlword=0) is S.SWITCH_ON_DISABLED
    assert c.next_state(S.FAULT, c.CW_FAULT_RESET, previous_controlword=0x80) is S.FAULT
    assert c.next_state(S.FAULT, c.CW_ENABLE_OPERATION) is S.FAULT


@pytest.mark.parametrize("start, cw, end", [
    (S.SWITCH_ON_DISABLED, c.CW_SHUTDOWN, S.READY_TO_SWITCH_ON),  # 2
    (S.READY_TO_SWITCH_ON, c.CW_SWITCH_ON, S.SWITCHED_ON),  # 3
    (S.SWITCHED_ON, c.CW_ENABLE_OPERATION, S.OPERATION_ENABLED),  # 4
    (S.OPERATION_ENABLED, c.CW_DISABLE_OPERATION, S.SWITCHED_ON),  # 5
    (S.SWITCHED_ON, c.CW_SHUTDOWN, S.READY_TO_SWITCH_ON),  # 6
    (S.READY_TO_SWITCH_ON, c.CW_DISABLE_VOLTAGE, S.SWITCH_ON_DISABLED),  # 7
    (S.OPERATION_ENABLED, c.CW_SHUTDOWN, S.READY_TO_SWITCH_ON),  # 8
    (S.OPERATION_ENABLED, c.CW_DISABLE_VOLTAGE, S.SWITCH_ON_DISABLED),  # 9
    (S.SWITCHED_ON, c.CW_QUICK_STOP, S.SWITCH_ON_DISABLED),  # 10
    (S.OPERATION_ENABLED, c.CW_QUICK_STOP, S.QUICK_STOP_ACTIVE),  # 11
    (S.QUICK_STOP_ACTIVE, c.CW_DISABLE_VOLTAGE, S.SWITCH_ON_DISABLED),  # 12
    (S.SWITCH_ON_DISABLED, c.CW_ENABLE_OPERATION, S.SWITCH_ON_DISABLED),  # no such transition
    (S.NOT_READY, c.CW_SHUTDOWN, S.NOT_READY),
])
def test_transitions(start, cw, end):
    assert c.next_state(start, cw) is end


def test_drive_events():
    assert c.drive_event(S.NOT_READY, c.DriveEvent.SELF_TEST_DONE) is S.SWITCH_ON_DISABLED
    for s in S:
        expected = S.FAULT if s is S.FAULT else S.FAULT_REACTION_ACTIVE
        assert c.drive_event(s, c.DriveEvent.FAULT_DETECTED) is expected
    assert c.drive_event(S.FAULT_REACTION_ACTIVE, c.DriveEvent.FAULT_REACTION_DONE) is S.FAULT
    assert c.drive_event(S.QUICK_STOP_ACTIVE, c.DriveEvent.QUICK_STOP_DONE) is S.SWITCH_ON_DISABLED


@pytest.mark.parametrize("start", list(S))
@pytest.mark.parametrize("target", [S.OPERATION_ENABLED, S.SWITCH_ON_DISABLED, S.SWITCHED_ON,
                                    S.READY_TO_SWITCH_ON])
def test_controlword_toward_reaches_the_target(start, target):
    state, cw_prev = start, 0
    if state in (S.NOT_READY, S.FAULT_REACTION_ACTIVE):
        state = c.drive_event(state, c.DriveEvent.SELF_TEST_DONE)
        state = c.drive_event(state, c.DriveEvent.FAULT_REACTION_DONE)
    for _ in range(6):
        if state is target:
            break
        cw = c.controlword_toward(state, target)
        state, cw_prev = c.next_state(state, cw, cw_prev), cw
    assert state is target


def test_controlword_toward_refuses_unreachable_targets():
    with pytest.raises(CommandRejected, match="OPERATION_ENABLED"):
        c.controlword_toward(S.SWITCHED_ON, S.FAULT)
