"""sd_notify: READY=1, WATCHDOG=1, STOPPING=1 as unix datagrams to $NOTIFY_SOCKET.
A no-op when not started by systemd (no $NOTIFY_SOCKET).

Sends never block: the socket is non-blocking, and a datagram the receiver has no room for
is dropped (``send`` returns False). A blocking send to a receiver that was not reading
(a full queue: 10 datagrams by default) stopped the daemon's main thread, which is where
SIGTERM's safe stop runs: the daemon then ignored SIGTERM until it was killed."""
from __future__ import annotations

import os
import socket


class Notifier:
    def __init__(self, address: str | None = None) -> None:
        address = address if address is not None else os.environ.get("NOTIFY_SOCKET")
        self.address = None
        if address:
            # a leading "@" names a socket in the abstract namespace
            self.address = "\0" + address[1:] if address.startswith("@") else address
        self._sock: socket.socket | None = None

    def send(self, state: str) -> bool:
        if self.address is None:
            return False
        try:
            if self._sock is None:
                self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM | socket.SOCK_CLOEXEC
                                           | socket.SOCK_NONBLOCK)
            self._sock.sendto(state.encode(), self.address)
            return True
        except OSError:
            return False

    def ready(self) -> bool:
        return self.send("READY=1")

    def watchdog(self) -> bool:
        return self.send("WATCHDOG=1")

    def stopping(self) -> bool:
        return self.send("STOPPING=1")

    def close(self) -> None:
        if self._sock is not None:
            self._sock.close()
            self._sock = None
