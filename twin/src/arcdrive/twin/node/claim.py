"""The twin's claim on its axis: a zenoh liveliness token ``arcdrive/<axis>/owner/drive/<holder>``.

The daemon watches these tokens (``arcdrive.service.daemon.ownership``): one holder is the
axis' drive, and its feedback is taken only when its attachment names that holder; a second
token faults the axis (DUPLICATE_DRIVE). The token lives as long as the session: a twin that
exits or is killed loses it, so a restarted twin is a new holder, told apart by its session.
"""
from __future__ import annotations

import os
import socket

import zenoh

from arcdrive.protocol import keys


class DriveClaim:
    def __init__(self, session: zenoh.Session, axis: str) -> None:
        self.holder = keys.holder_name(socket.gethostname(), os.getpid(), str(session.zid()))
        self.attachment = self.holder.encode()
        self._token = session.liveliness().declare_token(keys.key_owner(axis, "drive", self.holder))

    def close(self) -> None:
        try:
            self._token.undeclare()
        except zenoh.ZError:
            pass                                # the session is closed: the token went with it
