"""The one seam between the loop and a drive: send a DriveCommand, receive DriveFeedback.

Semantics shared by every backend: each command is the master's SYNC n (``seq`` = n mod 2**16)
and the drive answers it with the feedback of that SYNC (``arcdrive.protocol.can.cyclic``
says which position that is, synchronous or lockstep). ``receive`` returns the newest
feedback that arrived since the previous call (older ones are dropped), or None when nothing
new came within ``timeout_s``; with ``seq`` it waits for the feedback that echoes that command
(lockstep). ``wait_answer`` lets the real-time loop spend the time before its next deadline
blocked until the answer is in (a link that cannot block returns at once; the loop then takes
what arrived at the deadline). ``disable`` is the exit path's last word: zero force and "disable voltage", best
effort, never raising.

What a link counts is declared here (``counters`` and the class attributes below), so the
daemon reads it without probing. The daemon checks a link's type once, to watch the ownership
tokens that only zenoh drives declare.
"""
from __future__ import annotations

import abc

from arcdrive.protocol.can import cia402
from arcdrive.protocol.messages import DriveCommand, DriveFeedback


class DriveLink(abc.ABC):
    name = "drive"
    malformed = 0           # feedback frames that did not decode as DriveFeedback
    stale = 0               # feedback frames dropped as not newer than the last one taken
    answer_latency = None   # an ``AnswerLatency`` where the link can time its answers
    foreign = 0             # feedback frames from a drive that does not hold the axis
    horizon = False         # carries the split exchange (DriveHorizon / DriveHorizonFeedback)

    @classmethod
    def parse_options(cls, table) -> dict:
        """This backend's own keys of [axes.<n>.drive] (an ``arcdrive.runtime.table.Table``), as
        ``DriveConfig`` fields; the loader refuses every key no parser read. None by default."""
        return {}

    @abc.abstractmethod
    def send(self, command: DriveCommand) -> None: ...

    @abc.abstractmethod
    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None: ...

    def wait_answer(self, seq: int, timeout_s: float) -> bool:
        """Block until the answer to SYNC ``seq`` is in, or ``timeout_s`` has passed; the
        answer stays for the next ``receive``. True when it is in. By default the link cannot
        tell without taking the frame, and returns False at once."""
        return False

    def counters(self) -> dict[str, int]:
        """What the link refused or had injected, for the daemon's ``count.*`` figures."""
        return {"feedback_malformed": self.malformed, "feedback_stale": self.stale}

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
