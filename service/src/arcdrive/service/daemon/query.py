"""The queryable ``arcdrive/<axis>/query``: a Query in, the typed reply (Status, ConfigReply,
Estimates) or an ErrorReply out. It reads the loop's state; it never touches the loop."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import fields, is_dataclass

import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol.enums import MessageType, QueryTopic, Reason
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import ConfigEntry, ConfigReply, ErrorReply, Query
from arcdrive.service.config import AxisConfig, DaemonConfig

_UNITS = {"_s": "s", "_m": "m", "_mps": "m/s", "_mps2": "m/s^2", "_V": "V", "_hz": "Hz",
          "_rad_s": "rad/s"}


def config_entries(cfg: DaemonConfig, axis: AxisConfig) -> tuple[ConfigEntry, ...]:
    """The numeric settings of the loop and of one axis, as (key, value, unit)."""
    out = []
    for prefix, obj in (("loop", cfg.loop), ("stream", cfg.stream), ("safety", axis.safety),
                        ("motion", axis.motion)):
        for f in fields(obj):
            v = getattr(obj, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or is_dataclass(v):
                continue
            suffix = max((s for s in _UNITS if f.name.endswith(s)), key=len, default="")
            unit = _UNITS.get(suffix, "")  # the longest: omega_max_rad_s is rad/s, not s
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
        self.seq = 0
        self.answered = self.malformed = 0
        self._qs = [session.declare_queryable(keys.key_query(a.name),
                                              lambda q, a=a.name: self._on_query(a, q))
                    for a in cfg.axes]

    def _on_query(self, axis: str, query: zenoh.Query) -> None:
        reply = self.reply(axis, query.payload.to_bytes() if query.payload is not None else b"")
        self.answered += 1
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
        for q in self._qs:
            try:
                q.undeclare()
            except zenoh.ZError:
                pass
