"""The twin as a CiA 402 drive: the protocol's one cyclic drive emulation (``CyclicDrive``)
around the Stage, with a condition the front-ends and tests wait on. The zenoh and the CAN
node both use it, so a drive over either behaves identically (cycle semantics in
``arcdrive.protocol.can.cyclic``)."""
from __future__ import annotations

import threading

from arcdrive.protocol.can.cyclic import CyclicDrive
from arcdrive.protocol.messages import (
    DriveCommand, DriveFeedback, DriveHorizon, DriveHorizonFeedback)
from arcdrive.twin.stage import Stage


class VirtualDrive(CyclicDrive):
    def __init__(self, stage: Stage) -> None:
        super().__init__(stage, stage.read_m())
        self.stage = stage
        self.changed = threading.Condition()   # notified after every command and SYNC

    def command(self, cmd: DriveCommand | DriveHorizon, elements=None) -> None:
        with self.changed:
            super().command(cmd, elements)
            self.changed.notify_all()

    def sync(self) -> DriveFeedback | DriveHorizonFeedback:
        with self.changed:
            fb = super().sync()
            self.changed.notify_all()
            return fb

    def exchange(self, cmd: DriveCommand | DriveHorizon) -> DriveFeedback | DriveHorizonFeedback:
        with self.changed:
            return super().exchange(cmd)

    def own_stop_text(self) -> str:
        """What the log says of the drive's own stop (COMMAND_HORIZON_EXHAUSTED): where, and
        the horizon commands it refused since it started (each front-end adds its own)."""
        overtaken, discontinuous = self.refused
        return (f"the drive ran its horizon out and stopped the axis itself "
                f"(COMMAND_HORIZON_EXHAUSTED) at SYNC {self.grid}; horizon commands refused "
                f"since start: {overtaken} overtaken, {discontinuous} discontinuous")

    def prepare(self) -> None:
        with self.changed:
            super().prepare()

    def safety(self, kind) -> bool:
        with self.changed:
            changed = super().safety(kind)
            self.changed.notify_all()
            return changed

    def run_on(self, silent_s: float) -> int:
        with self.changed:
            run = super().run_on(silent_s)
            self.changed.notify_all()
            return run

    def fault(self) -> None:
        with self.changed:
            super().fault()
            self.changed.notify_all()

    def wait_for(self, predicate, timeout_s: float) -> bool:
        with self.changed:
            return self.changed.wait_for(lambda: predicate(self), timeout_s)
