"""A drive in the same process: a CiA 402 state machine in front of any plant with
``step(u_V) -> position_m`` (the composer passes the twin's Stage; service never imports it).

Like the virtual CAN drive: the command's controlword moves the state machine, the voltage is
applied for one sample only in OPERATION_ENABLED (else 0 V), and the feedback reports the
encoder in counts with the command's seq echoed.
"""
from __future__ import annotations

import threading
from typing import Protocol

from arcdrive.protocol.can import cia402
from arcdrive.protocol.enums import DriveState
from arcdrive.protocol.messages import DriveCommand, DriveFeedback
from arcdrive.protocol.messages.drive import POSITION_M_PER_COUNT
from arcdrive.service.drive.base import DriveLink


class Plant(Protocol):
    def step(self, u_V: float) -> float: ...


class InProcessDrive(DriveLink):
    name = "inprocess"

    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        self.state = DriveState.SWITCH_ON_DISABLED
        self.applied_V: list[float] = []      # what reached the plant, for tests that check it
        self.keep_history = False
        self._prev_cw = 0
        self._fb: DriveFeedback | None = None
        self._lock = threading.Lock()

    def send(self, command: DriveCommand) -> None:
        with self._lock:
            self.state = cia402.next_state(self.state, command.controlword, self._prev_cw)
            self._prev_cw = command.controlword
            u = command.u_v if self.state is DriveState.OPERATION_ENABLED else 0.0
            if self.keep_history:
                self.applied_V.append(u)
            y = self.plant.step(u)
            self._fb = DriveFeedback(seq=command.seq, statusword=cia402.statusword(self.state),
                                     position_counts=round(y / POSITION_M_PER_COUNT))

    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None:
        with self._lock:
            fb, self._fb = self._fb, None
        return fb
