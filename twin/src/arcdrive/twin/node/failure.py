"""A twin node that can serve no more: its receive path raised, or its bus failed. The drive
faults, as a drive's internal fault reaction does, so the stage gets 0 V from its next sample
on; the reason is logged with its traceback and kept, the node's threads stop, and the twin's
process ends with it (``app.serve`` raises ``DriveFault``) rather than run on answering
nothing while the daemon sees only silence."""
from __future__ import annotations

import logging
import threading

from arcdrive.twin.node.drive import VirtualDrive

log = logging.getLogger("arcdrive.twin")


class NodeFailure:
    def __init__(self, what: str, drive: VirtualDrive, io: threading.Lock,
                 stop: threading.Event) -> None:
        """``io``: the node's lock around the drive; ``stop``: its threads' stop."""
        self.what, self.drive, self._io, self._stop = what, drive, io, stop
        self.reason: str | None = None

    def fail(self, where: str, err: BaseException) -> None:
        """``err`` ended ``where``: the first reason is kept and logged; the drive faults. An
        error once the node is closing (its bus shut down under a read) is none."""
        if self._stop.is_set() and self.reason is None:
            return
        if self.reason is None:
            self.reason = f"{where} raised {type(err).__name__}: {err}"
            log.error("%s: %s; the drive faulted (0 V) and the twin stops serving", self.what,
                      self.reason, exc_info=err)
        self._stop.set()
        with self._io:
            self.drive.fault()
