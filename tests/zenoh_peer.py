"""What the in-process zenoh tests share: a session config and a peer session on the given
endpoints only (no scouting, no gossip), and polling a condition until a deadline."""
from __future__ import annotations

import json
import time

import zenoh


def zconf(connect=(), listen=(), mode="peer") -> zenoh.Config:
    """A session config on the given endpoints only: no multicast scouting, no gossip."""
    c = zenoh.Config()
    for key, value in (("mode", mode), ("scouting/multicast/enabled", False),
                       ("scouting/gossip/enabled", False), ("listen/endpoints", list(listen)),
                       ("connect/endpoints", list(connect))):
        c.insert_json5(key, json.dumps(value))
    return c


def peer_session(listen=(), connect=()) -> zenoh.Session:
    return zenoh.open(zconf(connect=connect, listen=listen))


def until(predicate, timeout_s: float = 10.0, every_s: float = 0.05) -> bool:
    """``predicate()`` once it holds, or its value at ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        time.sleep(every_s)
    return predicate()
