"""A drive in the same process: the protocol's CiA 402 drive emulation (``CyclicDrive``) in
front of any plant with ``step(u_V) -> position_m`` (the composer passes the twin's Stage;
service never imports it). Each ``send`` is a SYNC answered at once, in the semantics the
command's controlword asks for (``arcdrive.protocol.can.cyclic``), exactly as the twin's
nodes answer it over zenoh or CAN.
"""
from __future__ import annotations

import threading

from arcdrive.protocol.can.cyclic import CyclicDrive, Plant
from arcdrive.protocol.can.horizon import HorizonFrame
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.messages import DriveCommand, DriveFeedback
from arcdrive.service.drive.base import DriveLink


class InProcessDrive(DriveLink):
    name = "inprocess"
    horizon = True

    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        self.drive = CyclicDrive(plant)
        self.applied_V: list[float] = []      # what reached the plant, for tests that check it
        self.keep_history = False
        self._fb: DriveFeedback | None = None
        self._lock = threading.Lock()

    @classmethod
    def from_axis(cls, axis, *, session=None, plant=None) -> "InProcessDrive":
        if plant is None:
            raise ConfigError(f"axes.{axis.name}.drive.backend = 'inprocess' needs a plant passed "
                              "in by the composer; use 'zenoh' or 'can' for a separate twin")
        return cls(plant)

    @property
    def state(self):
        return self.drive.state

    def send(self, command: DriveCommand) -> None:
        with self._lock:
            before = self.drive.samples
            if type(command) is HorizonFrame:
                self.drive.command(command.head, command.elements())
                self._fb = self.drive.sync()
            else:
                self._fb = self.drive.exchange(command)
            self.drive.prepare()
            if self.keep_history:
                self.applied_V.extend([self.drive.last_applied_V] * (self.drive.samples - before))

    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None:
        with self._lock:
            fb, self._fb = self._fb, None
        return fb
