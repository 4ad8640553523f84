"""The publisher thread: takes items from the Outbox, encodes each once (one sequence number
per axis and key), and hands the bytes to every sink. Sinks: zenoh, the recorder, memory."""
from __future__ import annotations

import logging
import threading
from typing import Any, Protocol

from arcdrive.protocol import codec
from arcdrive.protocol.errors import EncodeError
from arcdrive.service.streaming.outbox import Item, Outbox

log = logging.getLogger("arcdrive.stream")


class Sink(Protocol):
    def deliver(self, item: Item, payload: bytes, seq: int) -> None: ...

    def close(self) -> None: ...


class Publisher:
    def __init__(self, outbox: Outbox, sinks: list[Sink]) -> None:
        self.outbox, self.sinks = outbox, sinks
        self.published = 0
        self.encode_errors = 0
        self._seq: dict[tuple[str, str], int] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="arcdrive-publisher", daemon=True)

    def start(self) -> "Publisher":
        self._thread.start()
        return self

    def _run(self) -> None:
        while True:
            item = self.outbox.take(0.05)
            if item is None:
                if self._stop.is_set():
                    return
                continue
            self._publish(item)

    def _publish(self, item: Item) -> None:
        key = (item.kind, item.axis)
        seq = self._seq.get(key, 0)
        self._seq[key] = (seq + 1) & 0xFFFF_FFFF
        try:
            payload = codec.encode(item.message, seq)
        except EncodeError as err:
            self.encode_errors += 1
            log.error("cannot encode %s for axis %s: %s", item.kind, item.axis, err)
            return
        for sink in self.sinks:
            try:
                sink.deliver(item, payload, seq)
            except Exception as err:  # noqa: BLE001 - one broken sink must not stop the others
                log.error("sink %s failed on %s: %s", type(sink).__name__, item.kind, err)
        self.published += 1

    def close(self, timeout_s: float = 5.0) -> None:
        """Publish what is queued, then stop the thread and close the sinks."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout_s)
        for sink in self.sinks:
            sink.close()


class MemorySink:
    """Keeps every item; ``wait_for`` blocks on a condition instead of sleeping (tests, demo)."""

    def __init__(self) -> None:
        self.items: list[tuple[Item, int]] = []
        self._cond = threading.Condition()

    def deliver(self, item: Item, payload: bytes, seq: int) -> None:
        with self._cond:
            self.items.append((item, seq))
            self._cond.notify_all()

    def of(self, kind: str, axis: str | None = None) -> list[Any]:
        with self._cond:
            return [i.message for i, _ in self.items
                    if i.kind == kind and (axis is None or i.axis == axis)]

    def wait_for(self, predicate, timeout_s: float) -> bool:
        with self._cond:
            return self._cond.wait_for(lambda: predicate(self), timeout_s)

    def close(self) -> None:
        pass
