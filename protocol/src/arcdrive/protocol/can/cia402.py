"""CiA 402 drive state machine as pure functions: controlword (0x6040) in, state and
statusword (0x6041) out. The virtual drive runs these; the daemon uses them to read a drive.

Transitions follow the numbering of CiA 402-2 (its "state machine" figure). Transitions the
drive makes on its own (0, 1, 12 on completion, 13, 14) are ``drive_event`` calls, not
controlword effects. Optional transition 16 (quick stop → enabled) is not supported.
"""
from enum import IntEnum

from arcdrive.protocol.enums import DriveState
from arcdrive.protocol.errors import CommandRejected, InconsistentFields

# Controlword commands (bits 7 fault reset, 3 enable operation, 2 quick stop (active low),
# 1 enable voltage, 0 switch on).
CW_DISABLE_VOLTAGE = 0x0000
CW_QUICK_STOP = 0x0002
CW_SHUTDOWN = 0x0006
CW_SWITCH_ON = 0x0007  # also "disable operation" from OPERATION_ENABLED
CW_DISABLE_OPERATION = 0x0007
CW_ENABLE_OPERATION = 0x000F
CW_FAULT_RESET = 0x0080  # acts on the rising edge of bit 7

# Statusword bits
SW_READY_TO_SWITCH_ON = 1 << 0
SW_SWITCHED_ON = 1 << 1
SW_OPERATION_ENABLED = 1 << 2
SW_FAULT = 1 << 3
SW_VOLTAGE_ENABLED = 1 << 4
SW_QUICK_STOP = 1 << 5  # active low: 0 while a quick stop is active
SW_SWITCH_ON_DISABLED = 1 << 6
SW_WARNING = 1 << 7
SW_REMOTE = 1 << 9
SW_TARGET_REACHED = 1 << 10
SW_INTERNAL_LIMIT = 1 << 11

MODES_OF_OPERATION_CST = 10  # 0x6060: cyclic synchronous torque (here: target voltage 0x2100)

# (mask, value) of the statusword per state, CiA 402-2 table "state coding".
_STATE_CODING: dict[DriveState, tuple[int, int]] = {
    DriveState.NOT_READY: (0x4F, 0x00),
    DriveState.SWITCH_ON_DISABLED: (0x4F, 0x40),
    DriveState.READY_TO_SWITCH_ON: (0x6F, 0x21),
    DriveState.SWITCHED_ON: (0x6F, 0x23),
    DriveState.OPERATION_ENABLED: (0x6F, 0x27),
    DriveState.QUICK_STOP_ACTIVE: (0x6F, 0x07),
    DriveState.FAULT_REACTION_ACTIVE: (0x4F, 0x0F),
    DriveState.FAULT: (0x4F, 0x08),
}


class Command(IntEnum):
    """What a controlword asks for (CiA 402-2 table "device control commands")."""

    NONE = 0  # a bit pattern that is no command: the state does not change
    SHUTDOWN = 1
    SWITCH_ON = 2  # == DISABLE_OPERATION when in OPERATION_ENABLED
    ENABLE_OPERATION = 3  # == "switch on + enable operation"
    DISABLE_VOLTAGE = 4
    QUICK_STOP = 5
    FAULT_RESET = 6


class DriveEvent(IntEnum):
    SELF_TEST_DONE = 1  # transition 1
    FAULT_DETECTED = 2  # transition 13, from any state
    FAULT_REACTION_DONE = 3  # transition 14
    QUICK_STOP_DONE = 4  # transition 12 on completion


def command_of(controlword: int, previous_controlword: int = 0) -> Command:
    """The command a controlword gives; fault reset needs bit 7 rising from the previous one."""
    cw = controlword & 0xFFFF
    if cw & 0x80:
        return Command.FAULT_RESET if not previous_controlword & 0x80 else Command.NONE
    if cw & 0x02 == 0:
        return Command.DISABLE_VOLTAGE
    if cw & 0x06 == 0x02:
        return Command.QUICK_STOP
    if cw & 0x07 == 0x06:
        return Command.SHUTDOWN
    return Command.ENABLE_OPERATION if cw & 0x08 else Command.SWITCH_ON


_TRANSITIONS: dict[tuple[DriveState, Command], DriveState] = {
    (DriveState.SWITCH_ON_DISABLED, Command.SHUTDOWN): DriveState.READY_TO_SWITCH_ON,  # 2
    (DriveState.READY_TO_SWITCH_ON, Command.SWITCH_ON): DriveState.SWITCHED_ON,  # 3
    (DriveState.READY_TO_SWITCH_ON, Command.ENABLE_OPERATION): DriveState.OPERATION_ENABLED,  # 3+4
    (DriveState.SWITCHED_ON, Command.ENABLE_OPERATION): DriveState.OPERATION_ENABLED,  # 4
    (DriveState.OPERATION_ENABLED, Command.SWITCH_ON): DriveState.SWITCHED_ON,  # 5
    (DriveState.SWITCHED_ON, Command.SHUTDOWN): DriveState.READY_TO_SWITCH_ON,  # 6
    (DriveState.READY_TO_SWITCH_ON, Command.DISABLE_VOLTAGE): DriveState.SWITCH_ON_DISABLED,  # 7
    (DriveState.READY_TO_SWITCH_ON, Command.QUICK_STOP): DriveState.SWITCH_ON_DISABLED,  # 7
    (DriveState.OPERATION_ENABLED, Command.SHUTDOWN): DriveState.READY_TO_SWITCH_ON,  # 8
    (DriveState.OPERATION_ENABLED, Command.DISABLE_VOLTAGE): DriveState.SWITCH_ON_DISABLED,  # 9
    (DriveState.SWITCHED_ON, Command.DISABLE_VOLTAGE): DriveState.SWITCH_ON_DISABLED,  # 10
    (DriveState.SWITCHED_ON, Command.QUICK_STOP): DriveState.SWITCH_ON_DISABLED,  # 10
    (DriveState.OPERATION_ENABLED, Command.QUICK_STOP): DriveState.QUICK_STOP_ACTIVE,  # 11
    (DriveState.QUICK_STOP_ACTIVE, Command.DISABLE_VOLTAGE): DriveState.SWITCH_ON_DISABLED,  # 12
    (DriveState.FAULT, Command.FAULT_RESET): DriveState.SWITCH_ON_DISABLED,  # 15
}


def next_state(state: DriveState, controlword: int, previous_controlword: int = 0) -> DriveState:
    """The state after the drive reads ``controlword``; unlisted pairs leave it unchanged."""
    return _TRANSITIONS.get((state, command_of(controlword, previous_controlword)), state)


def drive_event(state: DriveState, event: DriveEvent) -> DriveState:
    """The transitions a drive makes by itself."""
    if event is DriveEvent.FAULT_DETECTED:
        return state if state is DriveState.FAULT else DriveState.FAULT_REACTION_ACTIVE
    if event is DriveEvent.SELF_TEST_DONE and state is DriveState.NOT_READY:
        return DriveState.SWITCH_ON_DISABLED
    if event is DriveEvent.FAULT_REACTION_DONE and state is DriveState.FAULT_REACTION_ACTIVE:
        return DriveState.FAULT
    if event is DriveEvent.QUICK_STOP_DONE and state is DriveState.QUICK_STOP_ACTIVE:
        return DriveState.SWITCH_ON_DISABLED
    return state


def statusword(state: DriveState, *, voltage_enabled: bool = True, warning: bool = False,
               remote: bool = True, target_reached: bool = False,
               internal_limit: bool = False) -> int:
    """The statusword a drive in ``state`` reports (bit 4 is cleared with the voltage)."""
    value = _STATE_CODING[DriveState(state)][1]
    voltage_enabled = voltage_enabled and state is not DriveState.NOT_READY
    if state in (DriveState.SWITCH_ON_DISABLED, DriveState.FAULT):
        value |= SW_QUICK_STOP  # "x" in the coding; drives commonly report 1 here
    return (value | SW_VOLTAGE_ENABLED * voltage_enabled | SW_WARNING * warning
            | SW_REMOTE * remote | SW_TARGET_REACHED * target_reached
            | SW_INTERNAL_LIMIT * internal_limit)


def state_of(statusword: int) -> DriveState:
    """The state a statusword reports; raises InconsistentFields for a pattern that is none."""
    for state, (mask, value) in _STATE_CODING.items():
        if statusword & mask == value:
            return state
    raise InconsistentFields(
        f"statusword 0x{statusword:04X}: bits 0-3, 5, 6 form no CiA 402 state; accepted "
        "patterns (mask/value): " + ", ".join(
            f"{s.name} {m:#04x}/{v:#04x}" for s, (m, v) in _STATE_CODING.items()))


def controlword_toward(state: DriveState, target: DriveState) -> int:
    """The next controlword that moves a drive from ``state`` toward ``target``.

    Supported targets: SWITCH_ON_DISABLED, READY_TO_SWITCH_ON, SWITCHED_ON, OPERATION_ENABLED.
    From FAULT it is a fault reset (send 0 first so bit 7 rises).
    """
    if target not in _REACHABLE:
        raise CommandRejected(f"controlword_toward: {target!r} is not a target a controlword "
                              "can reach; use SWITCH_ON_DISABLED, READY_TO_SWITCH_ON, "
                              "SWITCHED_ON or OPERATION_ENABLED")
    if state is DriveState.FAULT:
        return CW_FAULT_RESET
    if target is DriveState.SWITCH_ON_DISABLED or state is DriveState.QUICK_STOP_ACTIVE:
        return CW_DISABLE_VOLTAGE
    if state is DriveState.SWITCH_ON_DISABLED or target is DriveState.READY_TO_SWITCH_ON:
        return CW_SHUTDOWN
    return CW_SWITCH_ON if target is DriveState.SWITCHED_ON else CW_ENABLE_OPERATION


_REACHABLE = (DriveState.SWITCH_ON_DISABLED, DriveState.READY_TO_SWITCH_ON,
              DriveState.SWITCHED_ON, DriveState.OPERATION_ENABLED)
