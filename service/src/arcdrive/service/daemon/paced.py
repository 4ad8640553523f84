"""One paced receive loop, shared by the command intake and the query server: take items from
a blocking ``recv`` no faster than a token bucket allows (``budget.Bucket``), so that a flood
waits in zenoh's bounded ring instead of costing the daemon's CPU.

With ``ordinary``, the thread that runs it leaves the real-time policy the daemon's threads
inherit (``loop.process_fifo_priority``) for SCHED_OTHER. The query server asks for it: what
it serves is read-only and may wait, and at a real-time priority a viewer's flood of queries
takes the CPU from every ordinary process on the host — the router that relays the drive's
feedback among them, whose starvation faults the axis FEEDBACK_WATCHDOG. The command drains
keep the real-time policy, so that an operator's command is not queued behind the host's
ordinary load; the stop path does not run here at all (the loop thread reads the safety key
itself)."""
from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from typing import Any

import zenoh

from arcdrive.service.daemon.budget import Bucket, Rate


def drain_paced(recv: Callable[[], Any], rate: Rate, closing: threading.Event,
                handle: Callable[[Any], None],
                discard: Callable[[Any], None] = lambda item: None,
                ordinary: bool = False) -> None:
    """Until ``closing`` is set or the channel closes: wait for a token, ``recv()`` one item,
    ``handle`` it. An item that arrives once closing is ``discard``-ed (close() wakes a blocked
    recv with one)."""
    if ordinary:
        _ordinary_policy()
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


def _ordinary_policy() -> None:
    """SCHED_OTHER for the calling thread only (Linux: a policy is per thread)."""
    try:
        if os.sched_getscheduler(0) != os.SCHED_OTHER:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except (OSError, AttributeError):
        pass                                  # not Linux, or not permitted: it stays as it is
