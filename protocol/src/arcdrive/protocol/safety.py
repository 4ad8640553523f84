"""The safety key's payloads, sans-IO: what a reader of ``cmd/safety`` needs to pick the stop
out of a flood.

A payload is ranked on one byte, the header's first (its message type): EmergencyStop 3,
Disable 2, Stop 1, anything else 0, so a flood of other payloads costs a reader one byte each.
Of a batch (everything that was pending), ``strongest`` decodes the strongest stop first (the
first to arrive within a kind), and the next one only if that one is malformed: the strongest
well-formed stop wins, with the header's seq and the Origin's session that identify it.
Everything the safety key carries can only take force away, so the strongest one subsumes the
rest of its batch (an EmergencyStop latches a fault; a Disable or Stop after it changes nothing).
"""
from __future__ import annotations

import threading
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass

from arcdrive.protocol import codec
from arcdrive.protocol.enums import MessageType
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import Disable, EmergencyStop, Stop

STRENGTH = {MessageType.EMERGENCY_STOP: 3, MessageType.DISABLE: 2, MessageType.STOP: 1}
RANK = {int(k): v for k, v in STRENGTH.items()}   # by the header's first byte


def rank(data: bytes) -> int:
    """The stop's strength by the payload's first byte; 0 for anything that is not a stop."""
    return RANK.get(data[0], 0) if data else 0


@dataclass(frozen=True, slots=True)
class SafetyCommand:
    """A well-formed stop: its kind, its header's seq and its Origin's session."""

    kind: MessageType
    seq: int
    session_id: int


@dataclass(frozen=True, slots=True)
class SafetyBatch:
    """What one look at the pending payloads found."""

    strongest: SafetyCommand | None
    read: int = 0          # payloads looked at
    refused: int = 0       # not a stop by their first byte, or a malformed stop
    skipped: int = 0       # stops not decoded: a stronger or earlier one of the batch won


def decode_stop(data: bytes) -> SafetyCommand | None:
    """The stop in ``data``; None when it is not a well-formed EmergencyStop, Disable or Stop."""
    try:
        env = codec.decode(data)
    except DecodeError:
        return None
    if not isinstance(env.message, (EmergencyStop, Disable, Stop)):
        return None
    return SafetyCommand(MessageType(data[0]), env.seq, env.message.origin.session_id)


def strongest(payloads: Iterable[bytes]) -> SafetyBatch:
    """The strongest well-formed stop of ``payloads`` (first arrival within a kind)."""
    stops: list[tuple[int, int, bytes]] = []        # (-rank, arrival, payload)
    read = 0
    for data in payloads:
        r = RANK.get(data[0], 0) if data else 0
        if r:
            stops.append((-r, read, data))
        read += 1
    refused = read - len(stops)
    stops.sort()
    for i, (_, _, data) in enumerate(stops):
        command = decode_stop(data)
        if command is not None:
            return SafetyBatch(command, read, refused, len(stops) - i - 1)
        refused += 1
    return SafetyBatch(None, read, refused, 0)


class StopQueues:
    """The safety key's payloads sorted as they arrive, by their first byte: each stop to the
    queue of its kind (its newest ``kept``), anything else only counted (its newest
    ``others_kept`` held, for a reader that answers a few). A stop never shares a queue with
    what is not one, so no flood of other payloads can push it out: a ring of 4,096 that held
    both lost stops to the bursts of thousands in which zenoh hands a congested link's backlog
    over. ``offer`` may be called from several threads at once (zenoh calls back from one per
    link); ``take`` from one reader."""

    def __init__(self, kept: int = 256, others_kept: int = 0) -> None:
        # one queue per kind of stop, the strongest first
        self._queues: list[deque[bytes]] = [deque(maxlen=kept) for _ in range(max(RANK.values()))]
        self.others: deque[bytes] = deque(maxlen=others_kept)
        self.arrived = 0                      # every payload offered
        self._count = threading.Lock()

    def offer(self, data: bytes) -> bool:
        """Sort one payload; True when it is a stop."""
        with self._count:
            self.arrived += 1
        r = RANK.get(data[0], 0) if data else 0
        (self._queues[len(self._queues) - r] if r else self.others).append(data)
        return bool(r)

    def take(self) -> list[bytes]:
        """Every stop queued, strongest kind first, each in arrival order."""
        out: list[bytes] = []
        for queue in self._queues:
            while queue:
                out.append(queue.popleft())
        return out
