"""Replay protection for commands from the network (sans-IO).

A client session sends every command with its ``Origin`` (the daemon run it addresses, its own
random session id) and a header seq that rises by one per command. The guard accepts a seq
once: newer than any seen from that session, or one of the ``WINDOW`` just below the newest
that has not come yet (two keys, two subscribers: an Enable may be overtaken by the Move sent
after it). Anything else is a copy: a replay, or a duplicate of the network.

A command for another daemon run is refused as WRONG_DAEMON, so what was captured before a
restart is worthless after it. The safety commands (EmergencyStop, Disable, Stop) may also
name no daemon (0): a client that cannot ask Status must still be able to stop an axis, and a
replayed stop can only take force away. Sessions are kept for the daemon's life up to ``SESSIONS_MAX``;
beyond that a new session is refused (NO_SESSION) rather than forgetting an old one, because a
forgotten session could be replayed from its start.
"""
from __future__ import annotations

import threading

from arcdrive.protocol.enums import Reason
from arcdrive.protocol.messages import Origin

WINDOW = 64            # seqs below the newest that may still arrive once (out of order)
SESSIONS_MAX = 65_536  # client sessions remembered per daemon run (each CLI call is one)
_HALF = 1 << 31


class ReplayGuard:
    def __init__(self, daemon_id: int) -> None:
        self.daemon_id = daemon_id
        self._sessions: dict[int, tuple[int, int]] = {}   # session → (newest seq, seen bitmap)
        self._lock = threading.Lock()
        self.refused = 0

    def check(self, origin: Origin, seq: int, safety: bool = False) -> tuple[Reason, str] | None:
        """None if the command is new; else (reason, text) — and the seq is not taken."""
        refusal = self._check(origin, seq, safety)
        if refusal is not None:
            self.refused += 1
        return refusal

    def _check(self, origin: Origin, seq: int, safety: bool) -> tuple[Reason, str] | None:
        if origin.session_id == 0:
            return Reason.NO_SESSION, ("a command over the network needs a client session "
                                       "(Origin.session_id ≠ 0); arcdrive clients set it")
        if origin.daemon_id != self.daemon_id and not (safety and origin.daemon_id == 0):
            return Reason.WRONG_DAEMON, (f"addressed to daemon {origin.daemon_id:016x}, this is "
                                         f"{self.daemon_id:016x}: a command from before a restart "
                                         "or for another daemon; ask Status again and resend")
        with self._lock:
            known = self._sessions.get(origin.session_id)
            if known is None:
                if len(self._sessions) >= SESSIONS_MAX:
                    return Reason.NO_SESSION, (f"{SESSIONS_MAX} client sessions already seen by "
                                               "this daemon run; restart it to accept new ones")
                self._sessions[origin.session_id] = (seq, 1)
                return None
            newest, seen = known
            ahead = (seq - newest) & 0xFFFF_FFFF
            if 0 < ahead < _HALF:                          # newer: slide the window
                seen = ((seen << ahead) | 1) & ((1 << WINDOW) - 1) if ahead < WINDOW else 1
                self._sessions[origin.session_id] = (seq, seen)
                return None
            behind = (newest - seq) & 0xFFFF_FFFF
            if behind < WINDOW and not seen >> behind & 1:
                self._sessions[origin.session_id] = (newest, seen | 1 << behind)
                return None
        return Reason.REPLAYED, (f"session {origin.session_id:016x} already sent seq {seq}"
                                 + (" or one newer" if behind >= WINDOW else "")
                                 + ": a replayed or duplicated command is never applied twice")
