"""Which axes the reachable daemons serve: one Status query on every axis' query key at once.

    for axis, status in list_axes(ZenohOptions.resolve(["tcp/127.0.0.1:7447"])):
        print(axis, status.state.name)

Every daemon's queryable answers for each of its axes under its own key
(``arcdrive/<axis>/query``), so the replies name the axes; one that does not decode, or that
is an error reply (a budget, a router's ACL), is counted, not dropped in silence.
"""
from __future__ import annotations

import secrets
from dataclasses import dataclass

import zenoh

from arcdrive.protocol import keys
from arcdrive.protocol.codec import decode, encode
from arcdrive.protocol.enums import QueryTopic
from arcdrive.protocol.errors import ConfigError, DecodeError
from arcdrive.protocol.header import SEQ_MAX
from arcdrive.protocol.messages import ErrorReply, Query, Status
from arcdrive.clients.api.session import ZenohOptions, open_session


@dataclass(frozen=True, slots=True)
class Axes:
    """The axes that answered (sorted by name) and how many replies were not a Status."""

    found: tuple[tuple[str, Status], ...]
    unreadable: tuple[str, ...] = ()   # one line per reply that was not a Status, saying why


def list_axes(options: ZenohOptions, timeout_s: float) -> Axes:
    found: dict[str, Status] = {}
    unreadable: list[str] = []
    session = open_session(options)
    try:
        query = encode(Query(QueryTopic.STATUS, secrets.randbits(64) | 1), secrets.randbelow(SEQ_MAX))
        for reply in session.get(keys.wildcard("query"), payload=query, timeout=timeout_s,
                                 target=zenoh.QueryTarget.ALL,
                                 consolidation=zenoh.ConsolidationMode.NONE):
            if reply.ok is None:
                unreadable.append(f"an error reply: {reply.err.payload.to_bytes()[:120]!r}")
                continue
            sample = reply.ok
            try:
                axis, _ = keys.parse(str(sample.key_expr))
                message = decode(sample.payload.to_bytes()).message
            except (ConfigError, DecodeError) as err:
                unreadable.append(f"{sample.key_expr}: {err}")
                continue
            if isinstance(message, Status):
                found[axis] = message
            elif isinstance(message, ErrorReply):
                unreadable.append(f"axis {axis}: refused ({message.reason.name}"
                                  + (f": {message.text})" if message.text else ")"))
    finally:
        session.close()
    return Axes(tuple(sorted(found.items())), tuple(unreadable))
