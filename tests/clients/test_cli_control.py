"""``arcdrive control`` against the fake daemon: each action reaches it, refusals exit 3."""
from __future__ import annotations

import pytest

from arcdrive.clients.cli import main
from arcdrive.protocol.enums import ControlLaw
from arcdrive.protocol.messages import ClearFault, Disable, EmergencyStop, Enable, ResetEstimates, SelectLaw


@pytest.mark.parametrize("action, message", [
    ("enable", Enable()), ("disable", Disable()), ("clear-fault", ClearFault()),
    ("reset-estimates", ResetEstimates()), ("emergency-stop", EmergencyStop()),
])
def test_each_action_is_sent_and_accepted(daemon, endpoint, capsys, action, message):
    assert main(["control", action, "--connect", endpoint]) == 0
    assert capsys.readouterr().out.strip() == f"{action}: accepted"
    assert daemon.commands[-1] == message


def test_select_law_and_its_refusal_while_enabled(daemon, endpoint, capsys):
    assert main(["control", "law", "DCARC2", "--connect", endpoint]) == 0
    assert daemon.commands[-1] == SelectLaw(ControlLaw.DCARC2)
    assert main(["control", "enable", "--connect", endpoint]) == 0
    rc = main(["control", "law", "PID", "--connect", endpoint])
    assert rc == 3 and "NOT_ALLOWED_IN_STATE" in capsys.readouterr().err


def test_law_needs_its_argument(daemon, endpoint, capsys):
    assert main(["control", "law", "--connect", endpoint]) == 2
    assert main(["control", "enable", "PID", "--connect", endpoint]) == 2
    assert daemon.commands == []


def test_stop_wait_disable_disables_even_while_a_fault_is_active(daemon, endpoint, capsys):
    from arcdrive.protocol.enums import Fault
    assert main(["control", "enable", "--connect", endpoint]) == 0
    daemon.faults = Fault.FEEDBACK_WATCHDOG  # as the watchdog leaves it
    assert main(["stop", "--wait", "--disable", "--connect", endpoint]) == 0
    out = capsys.readouterr()
    assert daemon.commands[-1] == Disable()
    assert "disable: accepted" in out.out
    assert "FAULT_ACTIVE" in out.err and "disabling all the same" in out.err
    assert "clear the fault" not in out.err       # disabling is not refused: no advice to clear first,
    assert "still active: FEEDBACK_WATCHDOG, until: arcdrive control clear-fault" in out.out  # after
    assert "<Fault" not in out.err + out.out
    assert main(["stop", "--wait", "--connect", endpoint]) == 3  # without --disable: refused


def test_enable_wait_reports_the_state_the_enable_reached(daemon, endpoint, capsys):
    assert main(["control", "enable", "--wait", "--connect", endpoint]) == 0
    assert capsys.readouterr().out.splitlines() == ["enable: accepted",
                                                    "the axis is OPERATION_ENABLED"]
    assert main(["control", "disable", "--wait", "--connect", endpoint]) == 2   # enable only


class _Drive:
    """A drive whose Status walks through ``states`` (then stays at the last)."""

    def __init__(self, *states):
        self.states, self.asked = list(states), 0

    def status(self):
        from arcdrive.protocol.messages import LoopStats, Status
        state, faults = self.states[min(self.asked, len(self.states) - 1)]
        self.asked += 1
        return Status(0.0, state, faults, ControlLaw.DCARC1, LoopStats(4e-4, 0.0, 0, 0, 1))


def test_an_enable_that_never_takes_effect_is_named_by_its_state_or_fault():
    from arcdrive.clients.commands.control import wait_enabled
    from arcdrive.protocol.enums import DriveState as S, Fault
    from arcdrive.protocol.errors import DriveFault, TransportTimeout

    ok = _Drive((S.SWITCH_ON_DISABLED, 0), (S.SWITCHED_ON, 0), (S.OPERATION_ENABLED, 0))
    assert wait_enabled(ok, 5.0) is S.OPERATION_ENABLED and ok.asked == 3
    with pytest.raises(DriveFault, match="faulted instead of enabling: FEEDBACK_WATCHDOG"):
        wait_enabled(_Drive((S.NOT_READY, 0), (S.FAULT, Fault.FEEDBACK_WATCHDOG)), 5.0)
    with pytest.raises(TransportTimeout, match="the axis is NOT_READY, not OPERATION_ENABLED"):
        wait_enabled(_Drive((S.NOT_READY, 0)), 0.2)
