"""A split drive's own clock while its master is silent: from ``SILENCE_S`` of silence on, the
drive runs what the horizon it holds says, then its own stop and the fault
(``CyclicDrive.run_on``), paced by the wall clock, as a drive on its own clock runs. Both
nodes run one; the node says when its master last spoke (``spoke``)."""
from __future__ import annotations

import logging
import threading
import time

from arcdrive.protocol.can.cyclic import SILENCE_S
from arcdrive.twin.node.drive import VirtualDrive

log = logging.getLogger("arcdrive.twin")


class SilenceWatch:
    def __init__(self, drive: VirtualDrive, io: threading.Lock, stop: threading.Event) -> None:
        """``io``: held while the node answers, so the drive runs on only between answers."""
        self.drive, self._io, self._stop = drive, io, stop
        self.last_command_s = time.monotonic()    # before the thread that reads it starts
        self._thread = threading.Thread(target=self._watch, name="twin-silence", daemon=True)
        self._thread.start()

    def spoke(self) -> float:
        """The master's command came now; returns the silence before it (s)."""
        now = time.monotonic()
        gap_s, self.last_command_s = now - self.last_command_s, now
        return gap_s

    def _watch(self) -> None:
        while not self._stop.wait(SILENCE_S / 4):
            silent_s = time.monotonic() - self.last_command_s
            if silent_s < SILENCE_S:
                continue
            with self._io:
                if self._stop.is_set():
                    return
                before = self.drive.drive_faults
                self.drive.run_on(silent_s)
                exhausted = self.drive.drive_faults & ~before
            if exhausted:
                log.warning("the daemon sent no command for %.0f ms: the drive ran its horizon "
                            "out and stopped the axis itself at y = %.6f m "
                            "(COMMAND_HORIZON_EXHAUSTED)", silent_s * 1e3,
                            self.drive.position_counts * 1e-6)

    def join(self, timeout_s: float) -> None:
        self._thread.join(timeout_s)
