"""The daemon notices two twins serving one axis: every twin holds a liveliness token
``arcdrive/<axis>/drive/twin/<zenoh id>`` (``arcdrive.twin.node.presence``), and every twin
connects to the daemon, so the daemon sees all of them even where zenoh peers do not forward
to one another. More than one on an axis is logged as an error naming the axis and the ids;
both would answer its drive commands and the loop would read two plants' feedback."""
from __future__ import annotations

import logging
import threading
from collections.abc import Iterable

import zenoh

from arcdrive.protocol import keys

log = logging.getLogger("arcdrive.daemon")


class TwinWatch:
    def __init__(self, session: zenoh.Session, axes: Iterable[str]) -> None:
        self.axes = set(axes)
        self.live: dict[str, set[str]] = {a: set() for a in self.axes}
        self._lock = threading.Lock()
        self._sub = session.liveliness().declare_subscriber(
            keys.wildcard("twin_present") + "/*", self._on_token, history=True)

    def _on_token(self, sample: zenoh.Sample) -> None:
        parts = str(sample.key_expr).split("/")
        if len(parts) != 5 or parts[1] not in self.axes:
            return
        axis, zid = parts[1], parts[4]
        with self._lock:
            ids = self.live[axis]
            if sample.kind == zenoh.SampleKind.PUT:
                ids.add(zid)
            else:
                ids.discard(zid)
            count, listed = len(ids), sorted(ids)
        if count > 1 and sample.kind == zenoh.SampleKind.PUT:
            log.error("two or more twins serve one axis", extra={
                "axis": axis, "twins": listed,
                "hint": "both answer its drive commands; stop all but one (arcdrive twin)"})

    def count(self, axis: str) -> int:
        with self._lock:
            return len(self.live.get(axis, ()))

    def close(self) -> None:
        try:
            self._sub.undeclare()
        except zenoh.ZError:
            pass
