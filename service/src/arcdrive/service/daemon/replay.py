"""Replay protection for commands from the network (sans-IO: the caller passes the time).

A client session sends every command with its ``Origin`` (the daemon run it addresses, its own
random session id) and a header seq that rises by one per command. The guard accepts a seq
once: newer than any seen from that session, or one of the ``WINDOW`` just below the newest
that has not come yet (two keys, two subscribers: an Enable may be overtaken by the Move sent
after it). Anything else is a copy: a replay, or a duplicate of the network.

A command for another daemon run is refused as WRONG_DAEMON, so what was captured before a
restart is worthless after it.

The safety commands (EmergencyStop, Disable, Stop) are never refused for want of a session, a
daemon id or room in the table: they can only take force away, so a client that cannot ask
Status, or a daemon whose table a flood filled, must still stop the axis. A copy of a stop
from a session the guard knows is still refused (REPLAYED), so a flood of one captured stop is
answered cheaply instead of being applied again and again.

The table holds ``sessions_max`` sessions (``[intake]``, 65,536 by default). When it is full,
the least recently used session idle for ``session_idle_min_s`` or more (``[intake]``, 10 s by
default) is forgotten; if none is, the new session is refused (NO_SESSION) and the sessions in
use go on. A forgotten session stays refused: its id goes
into a Bloom filter (``FORGOTTEN_BITS``), and a command from an id the filter holds is refused
REPLAYED, so what was captured from it cannot be replayed from its start. The filter errs only
one way: a new session can be taken for a forgotten one (the client opens another; the CLI
opens one per call). With ``FORGOTTEN_HASHES`` hashes, after 1 million forgotten sessions
that happens to 1 new session in 89,000, after 10 million to 1 in 25 (at the 1,900 new
sessions a second a flood brought, 10 million take 88 minutes).
"""
from __future__ import annotations

import threading
from collections import OrderedDict

from arcdrive.protocol.enums import Reason
from arcdrive.protocol.messages import Origin

WINDOW = 64              # seqs below the newest that may still arrive once (out of order)
FORGOTTEN_BITS = 1 << 26   # Bloom filter of forgotten session ids (8 MiB)
FORGOTTEN_HASHES = 4
_HALF = 1 << 31
_MASK64 = (1 << 64) - 1


class Forgotten:
    """A Bloom filter of 64-bit session ids (sans-IO, not thread-safe)."""

    def __init__(self, bits: int = FORGOTTEN_BITS, hashes: int = FORGOTTEN_HASHES) -> None:
        self._bits, self._hashes = bits, hashes
        self._table = bytearray(bits // 8)
        self.count = 0

    def _slots(self, session_id: int):
        # an id is chosen by the client: mix it (splitmix64) so that no choice of ids can aim
        # at one region of the table
        h = session_id
        for _ in range(self._hashes):
            h = (h + 0x9E3779B97F4A7C15) & _MASK64
            z = ((h ^ (h >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
            z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
            yield (z ^ (z >> 31)) % self._bits

    def add(self, session_id: int) -> None:
        for i in self._slots(session_id):
            self._table[i >> 3] |= 1 << (i & 7)
        self.count += 1

    def __contains__(self, session_id: int) -> bool:
        return self.count > 0 and all(self._table[i >> 3] >> (i & 7) & 1 for i in self._slots(session_id))


class ReplayGuard:
    def __init__(self, daemon_id: int, sessions_max: int, idle_min_s: float) -> None:
        self.daemon_id, self.sessions_max, self.idle_min_s = daemon_id, sessions_max, idle_min_s
        # session → (newest seq, seen bitmap, last used s); least recently used first
        self._sessions: OrderedDict[int, tuple[int, int, float]] = OrderedDict()
        self.forgotten = Forgotten()
        self._lock = threading.Lock()
        self.refused = 0
        self.evicted = 0

    @property
    def sessions(self) -> int:
        """Client sessions remembered now."""
        return len(self._sessions)

    def check(self, origin: Origin, seq: int, safety: bool = False,
              t_s: float = 0.0) -> tuple[Reason, str] | None:
        """None if the command is new; else (reason, text) — and the seq is not taken."""
        refusal = self._check(origin, seq, safety, t_s)
        if refusal is not None:
            self.refused += 1
        return refusal

    def _check(self, origin: Origin, seq: int, safety: bool,
               t_s: float) -> tuple[Reason, str] | None:
        sid = origin.session_id
        if sid == 0:
            return None if safety else (Reason.NO_SESSION, (
                "a command over the network needs a client session (Origin.session_id ≠ 0); "
                "arcdrive clients set it"))
        if origin.daemon_id != self.daemon_id and not safety:
            return Reason.WRONG_DAEMON, (f"addressed to daemon {origin.daemon_id:016x}, this is "
                                         f"{self.daemon_id:016x}: a command from before a restart "
                                         "or for another daemon; ask Status again and resend")
        with self._lock:
            known = self._sessions.get(sid)
            if known is None:
                return self._new(sid, seq, safety, t_s)
            newest, seen, _ = known
            self._sessions.move_to_end(sid)
            ahead = (seq - newest) & 0xFFFF_FFFF
            if 0 < ahead < _HALF:                          # newer: slide the window
                seen = ((seen << ahead) | 1) & ((1 << WINDOW) - 1) if ahead < WINDOW else 1
                self._sessions[sid] = (seq, seen, t_s)
                return None
            behind = (newest - seq) & 0xFFFF_FFFF
            if behind < WINDOW and not seen >> behind & 1:
                self._sessions[sid] = (newest, seen | 1 << behind, t_s)
                return None
            self._sessions[sid] = (newest, seen, t_s)
        return Reason.REPLAYED, (f"session {sid:016x} already sent seq {seq}"
                                 + (" or one newer" if behind >= WINDOW else "")
                                 + ": a replayed or duplicated command is never applied twice")

    def _new(self, sid: int, seq: int, safety: bool, t_s: float) -> tuple[Reason, str] | None:
        """A session not in the table (the lock is held)."""
        if sid in self.forgotten:
            if safety:
                return None                   # a stop, even a replayed one, takes force away
            return Reason.REPLAYED, (f"session {sid:016x} was idle and has been forgotten; its "
                                     "commands are refused so that none can be replayed: "
                                     "open a new client session")
        if len(self._sessions) >= self.sessions_max:
            oldest, (_, _, used_s) = next(iter(self._sessions.items()))
            if t_s - used_s < self.idle_min_s:
                if safety:
                    return None               # taken, not remembered: the table is in use
                return Reason.NO_SESSION, (
                    f"{self.sessions_max} client sessions were used within the last "
                    f"{self.idle_min_s:g} s; "
                    "a new one is accepted once one of them has been idle that long")
            del self._sessions[oldest]
            self.forgotten.add(oldest)
            self.evicted += 1
        self._sessions[sid] = (seq, 1, t_s)
        return None
