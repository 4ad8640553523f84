"""The queryable ``arcdrive/<axis>/query``: a Query in, the typed reply (Status, ConfigReply,
Estimates) or an ErrorReply out. It reads the loop's state; it never touches the loop.

Every client asks Status before its first command (it learns the daemon run from it), and a
viewer asks it too, so Status must not be rationed: the daemon cannot tell who asks (a query
carries no identity the asker cannot choose; its ``session_id`` is its own invention). Status is
therefore answered from a cached reply, never BUSY: the encoded reply is kept while the axis'
state, faults and law are those it shows and for at most ``STATUS_MAX_AGE_S`` (its t_s and
loop statistics may be that old), so an answer costs a receive and a send. Config, Estimates
and Extensions are budgeted like commands (``budget``: per axis and per asking session;
beyond either BUSY, an ErrorReply, counted ``query_busy``).

Each axis' queryable holds at most ``RING`` pending queries inside zenoh, and one thread takes
at most ``READS`` a second from it; what a flood puts beyond stays in zenoh's ring, where the
oldest are dropped unanswered. A viewer asking 1,300 Status a second is answered in full and
an operator's Status beside it waits at most ``RING / READS.per_s`` (85 ms) in the ring; only
a flood beyond ``READS`` can make a query go unanswered. A querier that waits for each answer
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

RING = 256                      # queries held per axis inside zenoh; beyond, the oldest go
READS = Rate(3000.0, 300)       # queries taken from the ring per second (answered or BUSY)
STATUS_MAX_AGE_S = 0.02         # a cached Status reply is rebuilt at least this often



_STATUS_QUERY_SIZE = len(codec.encode(Query(QueryTopic.STATUS, 1), 0))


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
                 counters: Callable[[str], dict[str, float]] | None = None,
                 status_key: Callable[[str], object] = lambda axis: None) -> None:
        """``status_key(axis)``: what a Status reply must show at once when it changes (the
        daemon gives state, faults and law); a cached reply with another key is rebuilt."""
        self.cfg, self.answer, self.counters = cfg, answer, counters
        self.status_key = status_key
        self._status: dict[str, tuple[object, float, bytes]] = {}   # axis → (key, built s, reply)
        self.status_cached = 0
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
                    lambda query: self._answer_dropping(axis, query), lambda query: query.drop(),
                    ordinary=True)

    def _answer_dropping(self, axis: str, query: zenoh.Query) -> None:
        try:
            self._on_query(axis, query)
        except zenoh.ZError:
            pass                              # the querier left before its answer
        finally:
            query.drop()

    def _on_query(self, axis: str, query: zenoh.Query) -> None:
        data = query.payload.to_bytes() if query.payload is not None else b""
        payload = self.cached_status(axis, data, time.monotonic())
        if payload is None:
            reply = self.reply(axis, data)
            self.seq = (self.seq + 1) & 0xFFFF_FFFF
            payload = codec.encode(reply, self.seq)
        query.reply(keys.key_query(axis), payload)

    def cached_status(self, axis: str, data: bytes, t_s: float) -> bytes | None:
        """The encoded Status reply for a well-formed Status query, built at most once per
        ``STATUS_MAX_AGE_S`` while ``status_key(axis)`` holds; None for any other query."""
        if len(data) != _STATUS_QUERY_SIZE or data[0] != MessageType.QUERY:
            return None
        try:
            env = codec.decode(data)
        except DecodeError:
            return None
        if type(env.message) is not Query or env.message.topic is not QueryTopic.STATUS:
            return None
        key = self.status_key(axis)
        cached = self._status.get(axis)
        if cached is not None and cached[0] == key and t_s - cached[1] < STATUS_MAX_AGE_S:
            self.status_cached += 1
            self.answered += 1
            return cached[2]
        self.answered += 1
        self.seq = (self.seq + 1) & 0xFFFF_FFFF
        payload = codec.encode(self.answer(axis, QueryTopic.STATUS), self.seq)
        self._status[axis] = (key, t_s, payload)
        return payload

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
        topic = env.message.topic
        if topic is not QueryTopic.STATUS and not self._budgets[axis].take(
                env.message.session_id, time.monotonic()):
            self.busy += 1
            return ErrorReply(Reason.BUSY, MessageType.QUERY, env.seq,
                              f"more than {QUERIES_SESSION.per_s:g} {topic.name} queries a second "
                              f"from this session or {QUERIES_AXIS.per_s:g} for axis {axis} "
                              "(Status is not rationed); ask less often")
        self.answered += 1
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
