"""The bounded queue between the loop and the publisher thread. ``offer`` never blocks: a full
queue drops the item and counts it, so a slow network can never stall the loop."""
from __future__ import annotations

import queue
from typing import Any, NamedTuple


class Item(NamedTuple):
    kind: str        # a protocol key name: "telemetry", "estimates", "status", "events"
    axis: str
    message: Any


class Outbox:
    def __init__(self, maxsize: int = 1024) -> None:
        self._q: queue.Queue[Item] = queue.Queue(maxsize)
        self.dropped = 0
        self.offered = 0

    def offer(self, kind: str, axis: str, message: Any) -> bool:
        self.offered += 1
        try:
            self._q.put_nowait(Item(kind, axis, message))
            return True
        except queue.Full:
            self.dropped += 1
            return False

    def take(self, timeout_s: float) -> Item | None:
        try:
            return self._q.get(timeout=timeout_s)
        except queue.Empty:
            return None
