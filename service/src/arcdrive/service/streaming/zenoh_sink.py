"""Publishes the encoded stream items on the protocol's keys, one publisher per axis and key."""
from __future__ import annotations

import zenoh

from arcdrive.protocol import keys
from arcdrive.service.streaming.outbox import Item


class ZenohSink:
    def __init__(self, session: zenoh.Session) -> None:
        self.session = session
        self._pubs: dict[tuple[str, str], zenoh.Publisher] = {}

    def deliver(self, item: Item, payload: bytes, seq: int) -> None:
        pub = self._pubs.get((item.kind, item.axis))
        if pub is None:
            pub = self._pubs[(item.kind, item.axis)] = self.session.declare_publisher(
                keys.key(item.kind, item.axis))
        pub.put(payload)

    def close(self) -> None:
        for pub in self._pubs.values():
            try:
                pub.undeclare()
            except zenoh.ZError:
                pass
        self._pubs.clear()
