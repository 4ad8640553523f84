"""A command the link cannot encode (a defect of ours, not the operator's) stops that axis
with LAW_ERROR and zero force; the loop and the daemon go on."""
from __future__ import annotations

import threading

from arcdrive.protocol.enums import DriveState, Fault
from arcdrive.protocol.errors import EncodeError
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.clock import FakeClock
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.twin import Stage
from loop_rig import ScriptedDrive, config
from arcdrive.protocol import messages as m


class RefusingDrive(ScriptedDrive):
    """Refuses to encode the command of cycle ``bad``, as a codec would."""

    def __init__(self, plant, bad: int) -> None:
        super().__init__(plant)
        self.bad, self.refused = bad, 0

    def send(self, command):
        if self.n == self.bad and not self.refused:
            self.refused += 1
            raise EncodeError("DriveCommand u_v = nan is not finite")
        super().send(command)


def test_an_unencodable_command_faults_its_axis_and_the_loop_runs_on():
    cfg = config()
    drive = RefusingDrive(Stage(), bad=40)
    core = AxisCore(cfg.axes[0], cfg.loop.period_s)
    loop = ControlLoop([AxisSlot(core, drive)], cfg.loop, FakeClock(0.0), None, cfg.stream)
    loop.axes[0].inbox.put((m.Enable(), 1))
    loop.run(threading.Event(), max_cycles=200)
    assert drive.refused == 1
    assert core.faults & Fault.LAW_ERROR
    assert loop.n >= 199                               # it ran every cycle asked for
    assert drive.sent[-1].u_v == 0.0 and drive.state is not DriveState.OPERATION_ENABLED
