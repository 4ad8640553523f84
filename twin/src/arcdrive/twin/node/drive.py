"""The twin as a CiA 402 drive, sans-IO: controlwords move the state machine, ``sample``
applies the latest command for one T_s (0 V unless OPERATION_ENABLED) and reads the encoder.

Used by both front-ends, so a drive over zenoh and one over CAN behave identically.
"""
from __future__ import annotations

import threading

from arcdrive.protocol.can import cia402
from arcdrive.protocol.enums import DriveState
from arcdrive.protocol.messages import DriveCommand, DriveFeedback
from arcdrive.protocol.messages.drive import POSITION_M_PER_COUNT
from arcdrive.twin.stage import Stage


class VirtualDrive:
    def __init__(self, stage: Stage) -> None:
        self.stage = stage
        self.state = cia402.drive_event(DriveState.NOT_READY, cia402.DriveEvent.SELF_TEST_DONE)
        self.u_V = 0.0                     # latest commanded voltage (zero-order hold)
        self.seq = 0                       # seq of the latest command
        self.controlword = 0
        self.commands = 0                  # commands received
        self.samples = 0                   # samples stepped
        self.last_applied_V = 0.0          # what the last sample actually applied
        self.position_counts = 0           # encoder at the last sample, counts of 1 µm
        self.enabled_seen = False          # OPERATION_ENABLED was reached at least once
        self.changed = threading.Condition()   # notified after every command and sample

    def command(self, cmd: DriveCommand) -> None:
        with self.changed:
            self.state = cia402.next_state(self.state, cmd.controlword, self.controlword)
            self.controlword, self.u_V, self.seq = cmd.controlword, cmd.u_v, cmd.seq
            self.enabled_seen |= self.state is DriveState.OPERATION_ENABLED
            self.commands += 1
            self.changed.notify_all()

    def sample(self) -> DriveFeedback:
        with self.changed:
            u = self.u_V if self.state is DriveState.OPERATION_ENABLED else 0.0
            y = self.stage.step(u)
            self.last_applied_V = u
            self.samples += 1
            self.position_counts = round(y / POSITION_M_PER_COUNT)
            fb = DriveFeedback(seq=self.seq, statusword=cia402.statusword(self.state),
                               position_counts=self.position_counts)
            self.changed.notify_all()
            return fb

    def statusword(self) -> int:
        return cia402.statusword(self.state)

    def fault(self) -> None:
        """An internal fault (e.g. a test's injected one): FAULT until a fault reset."""
        with self.changed:
            s = cia402.drive_event(self.state, cia402.DriveEvent.FAULT_DETECTED)
            self.state = cia402.drive_event(s, cia402.DriveEvent.FAULT_REACTION_DONE)
            self.changed.notify_all()

    def wait_for(self, predicate, timeout_s: float) -> bool:
        with self.changed:
            return self.changed.wait_for(lambda: predicate(self), timeout_s)
