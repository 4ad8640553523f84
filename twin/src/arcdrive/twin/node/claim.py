"""The twin's claim on its axis: the liveliness token ``arcdrive/<axis>/owner/drive/<holder>``
(``keys.key_owner``), the one token a drive holds, watched by the daemon
(``arcdrive.service.daemon.ownership``).

- **At start** the twin asks for the drive tokens of its axis and refuses to start, naming the
  holder, if one answers: two drives would both answer the daemon. A router forwards that
  question; zenoh peers do not forward it for one another, so on a peer network (every twin
  connected to the daemon) a second twin may not see the first, and then:
- **the daemon sees both tokens** and faults the axis DUPLICATE_DRIVE (zero force), taking
  feedback from neither until one is gone. With one holder it takes feedback only from it
  (the holder rides as the attachment of every DriveFeedback).
- A token lives as long as its session: a twin that exits or is killed loses it, so a
  restarted twin is a new holder, told apart from a second one by its session.
"""
from __future__ import annotations

import os
import socket

import zenoh

from arcdrive.protocol import keys
from arcdrive.protocol.errors import ConfigError

LOOK_S = 1.0  # how long a starting twin waits for another drive's token to answer


class DriveClaim:
    def __init__(self, session: zenoh.Session, axis: str, look_s: float = LOOK_S) -> None:
        self.holder = keys.holder_name(socket.gethostname(), os.getpid(), str(session.zid()))
        self.attachment = self.holder.encode()
        replies = session.liveliness().get(keys.key_owner(axis, "drive"), timeout=look_s)
        # a token on any key but the literal axis's (a wildcard) claims no axis
        held = sorted({keys.literal_holder(r.ok.key_expr, axis, "drive")
                       for r in replies if r.ok is not None} - {None})
        if held:
            raise ConfigError(
                f"twin {axis}: another drive already holds axis {axis!r} ("
                + "; ".join(keys.describe_holder(h) for h in held) + "); stop it first, or "
                "give this one another node.axis: two drives would both answer the daemon")
        self._token = session.liveliness().declare_token(keys.key_owner(axis, "drive", self.holder))

    def close(self) -> None:
        try:
            self._token.undeclare()
        except zenoh.ZError:
            pass                                # the session is closed: the token went with it
