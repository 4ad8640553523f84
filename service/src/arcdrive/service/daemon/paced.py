"""One paced receive loop, shared by the command intake and the query server: take items from
a blocking ``recv`` no faster than a token bucket allows (``budget.Bucket``), so that a flood
waits in zenoh's bounded ring instead of costing the daemon's CPU."""
from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import zenoh

from arcdrive.service.daemon.budget import Bucket, Rate


def drain_paced(recv: Callable[[], Any], rate: Rate, closing: threading.Event,
                handle: Callable[[Any], None],
                discard: Callable[[Any], None] = lambda item: None) -> None:
    """Until ``closing`` is set or the channel closes: wait for a token, ``recv()`` one item,
    ``handle`` it. An item that arrives once closing is ``discard``-ed (close() wakes a blocked
    recv with one)."""
    reads = Bucket(rate, time.monotonic())
    while not closing.is_set():
        wait = reads.wait_s(time.monotonic())
        if wait > 0 and closing.wait(wait):
            return
        try:
            item = recv()
        except (zenoh.ZError, StopIteration, RuntimeError):
            return                            # the session closed
        if closing.is_set():
            discard(item)
            return                            # close() woke us
        reads.take(time.monotonic())
        handle(item)
