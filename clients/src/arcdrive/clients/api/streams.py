"""Decoded zenoh streams, and "is the daemon's end there" as an event to wait on."""
from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import zenoh

from arcdrive.protocol.codec import decode
from arcdrive.protocol.errors import DecodeError


class Subscription:
    """A decoded stream: ``callback(seq, message)`` on zenoh's thread. Close it, or use ``with``.

    Payloads that do not decode, or decode to a message not of this stream, are counted in
    ``rejected`` (the latest error kept in ``last_error``), never passed on. An exception the
    callback raises is kept in ``callback_error`` and does not stop the stream.
    """

    def __init__(self, session: zenoh.Session, key_expr: str, expected: type,
                 callback: Callable[[int, Any], None]) -> None:
        self.key_expr, self.rejected = key_expr, 0
        self.last_error: DecodeError | None = None
        self.callback_error: BaseException | None = None
        self._expected, self._callback = expected, callback
        self._sub = session.declare_subscriber(key_expr, self._on_sample)

    def _on_sample(self, sample: zenoh.Sample) -> None:
        try:
            env = decode(sample.payload.to_bytes())
            if not isinstance(env.message, self._expected):
                raise DecodeError(f"{type(env.message).__name__} on {self.key_expr}, where only "
                                  f"{self._expected.__name__} is published")
        except DecodeError as err:
            self.rejected += 1
            self.last_error = err
            return
        try:
            self._callback(env.seq, env.message)
        except Exception as err:  # a broken consumer must not kill zenoh's thread
            self.callback_error = err

    def close(self) -> None:
        self._sub.undeclare()

    def __enter__(self) -> Subscription:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Matched:
    """Whether the daemon's end of a publisher/querier exists, as an Event to wait on."""

    def __init__(self, entity: zenoh.Publisher | zenoh.Querier) -> None:
        self.event = threading.Event()
        self._listener = entity.declare_matching_listener(self._on_status)
        if entity.matching_status.matching:
            self.event.set()

    def _on_status(self, status: zenoh.MatchingStatus) -> None:
        (self.event.set if status.matching else self.event.clear)()

    def close(self) -> None:
        self._listener.undeclare()
