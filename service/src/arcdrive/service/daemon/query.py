"""The queryable ``arcdrive/<axis>/query``: a Query in, the typed reply (Status, ConfigReply,
Estimates) or an ErrorReply out. It reads the loop's state; it never touches the loop.

Queries are budgeted like commands (``budget``): per axis and per asking session. Each axis'
queryable holds at most ``RING`` pending queries inside zenoh, and one thread takes at most
``READS`` a second from it. A query that does not decode is answered MALFORMED; a valid one
within both budgets (its ``session_id`` and the axis) is answered, beyond either BUSY (an
ErrorReply, cheap, counted ``query_busy``); what a flood puts beyond ``READS`` stays in
zenoh's ring, where the oldest are dropped unanswered. A querier that waits for each answer
is never met with silence; a viewer asking at full speed cannot slow the loop.
"""
from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import fields, is_dataclass

import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol.enums import MessageType, QueryTopic, Reason
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import ConfigEntry, ConfigReply, ErrorReply, Query
from arcdrive.protocol.units import unit_of
from arcdrive.service.config import AxisConfig, DaemonConfig
from arcdrive.service.daemon.paced import drain_paced
from arcdrive.service.daemon.budget import QUERIES_AXIS, QUERIES_SESSION, Budget, Rate

RING = 32                       # queries held per axis inside zenoh; beyond, the oldest go
READS = Rate(1000.0, 100)       # queries taken from the ring per second (answered or BUSY)



def config_entries(cfg: DaemonConfig, axis: AxisConfig) -> tuple[ConfigEntry, ...]:
    """The numeric settings of the loop and of one axis, as (key, value, unit)."""
    out = []
    for prefix, obj in (("loop", cfg.loop), ("stream", cfg.stream), ("safety", axis.safety),
                        ("motion", axis.motion)):
        for f in fields(obj):
            v = getattr(obj, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or is_dataclass(v):
                continue
            unit = unit_of(f.name)  # the longest suffix: omega_max_rad_s is rad/s, not s
            out.append(ConfigEntry(f"{prefix}.{f.name}".lower()[:32], float(v), unit))
    return tuple(out[:64])


def counter_entries(counters: dict[str, float]) -> tuple[ConfigEntry, ...]:
    """The daemon's counters as ConfigReply entries ``count.<name>`` (Status has no field for
    them): intake rejects, malformed feedback and queries, drops, injected faults."""
    return tuple(ConfigEntry(f"count.{k}"[:32], float(min(v, 1e12)), "")
                 for k, v in counters.items())


class QueryServer:
    """CONFIG replies carry the numeric config and, after it, the ``count.*`` entries of
    ``counters(axis)`` (at most 64 entries in all)."""

    def __init__(self, session: zenoh.Session, cfg: DaemonConfig,
                 answer: Callable[[str, QueryTopic], object],
                 counters: Callable[[str], dict[str, float]] | None = None) -> None:
        self.cfg, self.answer, self.counters = cfg, answer, counters
        self._session = session
        self.seq = 0
        self.answered = self.malformed = self.busy = 0
        self._closing = threading.Event()
        self._budgets = {a.name: Budget(QUERIES_AXIS, QUERIES_SESSION, time.monotonic())
                         for a in cfg.axes}
        self._qs, self._threads = [], []
        for a in cfg.axes:
            q = session.declare_queryable(keys.key_query(a.name), zenoh.handlers.RingChannel(RING))
            t = threading.Thread(target=self._drain, args=(a.name, q), daemon=True,
                                 name=f"query-{a.name}")
            self._qs.append(q)
            self._threads.append(t)
            t.start()

    def _drain(self, axis: str, queryable: zenoh.Queryable) -> None:
        drain_paced(queryable.recv, READS, self._closing,
                    lambda query: self._answer_dropping(axis, query), lambda query: query.drop())

    def _answer_dropping(self, axis: str, query: zenoh.Query) -> None:
        try:
            self._on_query(axis, query)
        except zenoh.ZError:
            pass                              # the querier left before its answer
        finally:
            query.drop()
    def _on_query(self, axis: str, query: zenoh.Query) -> None:
        reply = self.reply(axis, query.payload.to_bytes() if query.payload is not None else b"")
        self.seq = (self.seq + 1) & 0xFFFF_FFFF
        query.reply(keys.key_query(axis), codec.encode(reply, self.seq))

    def reply(self, axis: str, data: bytes) -> object:
        try:
            env = codec.decode(data)
        except DecodeError as err:
            self.malformed += 1
            return ErrorReply(Reason.MALFORMED, None, 0, str(err).encode()[:200].decode(errors="ignore"))
        if type(env.message) is not Query:
            self.malformed += 1
            return ErrorReply(Reason.UNKNOWN_COMMAND, codec.message_type(env.message), env.seq,
                              "the query key accepts Query messages only")
        if not self._budgets[axis].take(env.message.session_id, time.monotonic()):
            self.busy += 1
            return ErrorReply(Reason.BUSY, MessageType.QUERY, env.seq,
                              f"more than {QUERIES_SESSION.per_s:g} queries a second from this "
                              f"session or {QUERIES_AXIS.per_s:g} for axis {axis}; ask less often")
        self.answered += 1
        topic = env.message.topic
        if topic is QueryTopic.CONFIG:
            entries = config_entries(self.cfg, self.cfg.axis(axis))
            if self.counters is not None:
                entries += counter_entries(self.counters(axis))
            return ConfigReply(entries[:64])
        result = self.answer(axis, topic)
        if result is None:
            return ErrorReply(Reason.UNSUPPORTED, MessageType.QUERY, env.seq,
                              f"{topic.name} is not available for axis {axis} (e.g. PID has no θ̂)")
        return result

    def close(self) -> None:
        """Wake each thread (a query only this session sees), join it, then undeclare."""
        self._closing.set()
        for a in self.cfg.axes:
            try:
                self._session.get(keys.key_query(a.name), lambda reply: None, timeout=0.2,
                                  allowed_destination=zenoh.Locality.SESSION_LOCAL)
            except zenoh.ZError:
                pass
        for t in self._threads:
            t.join(2.0)
        for q in self._qs:
            try:
                q.undeclare()
            except (zenoh.ZError, RuntimeError):
                pass
        self._qs, self._threads = [], []
