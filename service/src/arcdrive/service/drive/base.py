"""The one seam between the loop and a drive: send a DriveCommand, receive DriveFeedback.

Semantics shared by every backend: a command sent is applied by the drive for the next sample;
``receive`` returns the newest feedback that arrived since the previous call (older ones are
dropped), or None when nothing new came within ``timeout_s``. With ``seq`` it waits for the
feedback that echoes that command (lockstep). ``disable`` is the exit path's last word: zero
force and "disable voltage", best effort, never raising.
"""
from __future__ import annotations

import abc

from arcdrive.protocol.can import cia402
from arcdrive.protocol.messages import DriveCommand, DriveFeedback


class DriveLink(abc.ABC):
    name = "drive"

    @abc.abstractmethod
    def send(self, command: DriveCommand) -> None: ...

    @abc.abstractmethod
    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None: ...

    def exchange(self, command: DriveCommand, timeout_s: float) -> DriveFeedback | None:
        self.send(command)
        return self.receive(timeout_s, command.seq)

    def disable(self, seq: int = 0) -> None:
        try:
            self.send(DriveCommand(seq=seq & 0xFFFF, controlword=cia402.CW_DISABLE_VOLTAGE, u_v=0.0))
        except Exception:  # noqa: BLE001 - the exit path must go on to close()
            pass

    def close(self) -> None:
        """Release the transport; idempotent."""

    def __enter__(self) -> "DriveLink":
        return self

    def __exit__(self, *exc: object) -> None:
        self.disable()
        self.close()
