"""One owner per axis, through zenoh liveliness tokens ``arcdrive/<axis>/owner/<role>/<holder>``.

- **Daemon**: at start the daemon asks for the daemon tokens of each of its axes; if one is
  held, it refuses to start and names the holder (host, pid, zenoh session). Then it declares
  its own and asks again: of two daemons that started at the same instant, the one whose
  holder name sorts higher gives way, so exactly one remains.
- **Drive**: the daemon watches the drive tokens of each zenoh axis (the twin declares one,
  ``arcdrive.twin.node.claim``, and refuses to start where it can see another's). With exactly one holder, the link takes feedback only from
  it (the holder rides as the feedback's attachment), and a new holder is a new stream: a
  restarted twin is told apart from a second one by its session, not by sequence numbers.
  With two or more, the link takes no feedback at all and the axis is faulted
  DUPLICATE_DRIVE (zero force), again every ``REASSERT_S`` while the conflict lasts, so a
  ClearFault cannot close the loop on a mixed stream.

A token lives as long as its session: a daemon or twin that exits or is killed loses it.
"""
from __future__ import annotations

import logging
import os
import socket
import threading
from collections.abc import Callable

import zenoh

from arcdrive.protocol import keys
from arcdrive.protocol.enums import Fault
from arcdrive.protocol.errors import ConfigError
from arcdrive.service.safety.link_fault import LinkFault

log = logging.getLogger("arcdrive.daemon")
ASK_TIMEOUT_S = 1.0     # how long the daemon waits for token replies at start
REASSERT_S = 0.05       # while two drives hold an axis, its fault is raised again this often


class AxisHeld(ConfigError):
    """Another daemon holds an axis this one is configured for."""


def _ask(session: zenoh.Session, axis: str, role: str, timeout_s: float) -> set[str]:
    """The holders of ``role`` tokens on ``axis``; a token on any other key is not one."""
    replies = session.liveliness().get(keys.key_owner(axis, role), timeout=timeout_s)
    holders = {keys.literal_holder(r.ok.key_expr, axis, role) for r in replies if r.ok is not None}
    return holders - {None}


class Ownership:
    def __init__(self, session: zenoh.Session, axes: list[str]) -> None:
        self.session, self.axes = session, list(axes)
        self.holder = keys.holder_name(socket.gethostname(), os.getpid(), str(session.zid()))
        self._tokens: list = []
        self._subs: list = []
        self._drives: dict[str, set[str]] = {a: set() for a in axes}
        self._conflicts: dict[str, Callable[[], None]] = {}
        self._lock = threading.Lock()
        self._closing = threading.Event()
        self._thread: threading.Thread | None = None
        self.duplicates = {a: 0 for a in axes}   # times a second drive appeared, per axis
        self.ignored = {a: 0 for a in axes}      # tokens on a key that is not the literal axis

    # ---- the daemon's own claim --------------------------------------------------------------
    def claim(self, timeout_s: float = ASK_TIMEOUT_S) -> None:
        """Declare this daemon's token on every axis, or AxisHeld naming who holds one."""
        for axis in self.axes:
            self._refuse_if_held(axis, _ask(self.session, axis, "daemon", timeout_s))
        self._tokens = [self.session.liveliness().declare_token(
            keys.key_owner(a, "daemon", self.holder)) for a in self.axes]
        for axis in self.axes:          # two daemons that asked at the same instant: one stays
            others = _ask(self.session, axis, "daemon", timeout_s) - {self.holder}
            if any(o < self.holder for o in others):
                self.close()
                self._refuse_if_held(axis, others)

    def _refuse_if_held(self, axis: str, holders: set[str]) -> None:
        if holders:
            who = "; ".join(keys.describe_holder(h) for h in sorted(holders))
            raise AxisHeld(f"axis {axis} is already driven by another daemon ({who}); stop that "
                           "daemon first, or give this one other axes: one daemon per axis")

    # ---- the drives' tokens ------------------------------------------------------------------
    def watch_drive(self, axis: str, link, on_conflict: Callable[[LinkFault], None]) -> None:
        """Follow the drive tokens of ``axis``: ``link.accept_only`` the sole holder, and call
        ``on_conflict`` (queue a LinkFault for the loop) while there are two or more."""
        self._conflicts[axis] = lambda: on_conflict(self._fault(axis))
        # closed before the subscriber exists: its first callback (zenoh's thread, the history)
        # may open the link for the holder before declare_subscriber returns
        link.accept_only(None)          # until a drive token is seen, no feedback is taken
        self._subs.append(self.session.liveliness().declare_subscriber(
            keys.key_owner(axis, "drive"),
            lambda sample, axis=axis, link=link: self._on_drive(axis, link, sample), history=True))
        if self._thread is None:
            self._thread = threading.Thread(target=self._reassert, name="ownership", daemon=True)
            self._thread.start()

    def _on_drive(self, axis: str, link, sample: zenoh.Sample) -> None:
        holder = keys.literal_holder(sample.key_expr, axis, "drive")
        if holder is None:
            self.ignored[axis] += 1
            if self.ignored[axis] == 1:       # a token flood costs a count, not a log flood
                log.warning("owner token ignored: not a literal drive token of this axis; "
                            "further ones are counted (owner_tokens_ignored)",
                            extra={"axis": axis, "key": str(sample.key_expr)})
            return
        with self._lock:                # callbacks may overlap: the link follows the set in order
            held = self._drives[axis]
            was = len(held)
            (held.add if sample.kind == zenoh.SampleKind.PUT else held.discard)(holder)
            now = sorted(held)
            link.accept_only(now[0].encode() if len(now) == 1 else None)
        if len(now) == 1:
            log.info("drive holds axis", extra={"axis": axis, "drive": keys.describe_holder(now[0])})
        if len(now) > 1:
            if was <= 1:
                self.duplicates[axis] += 1
                log.error("two drives on one axis: feedback refused, axis faulted",
                          extra={"axis": axis, "drives": [keys.describe_holder(h) for h in now]})
            self._conflicts[axis]()

    def _fault(self, axis: str) -> LinkFault:
        with self._lock:
            held = sorted(self._drives[axis])
        return LinkFault(Fault.DUPLICATE_DRIVE, f"{len(held)} drives hold axis {axis}: "
                         + "; ".join(keys.describe_holder(h) for h in held)
                         + ". Stop all but one, then: arcdrive control clear-fault")

    def _reassert(self) -> None:
        while not self._closing.wait(REASSERT_S):
            with self._lock:
                busy = [a for a, held in self._drives.items() if len(held) > 1]
            for axis in busy:
                self._conflicts[axis]()

    def drives(self, axis: str) -> int:
        with self._lock:
            return len(self._drives[axis])

    def close(self) -> None:
        self._closing.set()
        for entity in self._subs + self._tokens:
            try:
                entity.undeclare()
            except zenoh.ZError:
                pass
        self._subs, self._tokens = [], []
        if self._thread is not None:
            self._thread.join(1.0)
            self._thread = None
