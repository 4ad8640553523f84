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
            unit = next((u for s, u in _UNITS.items() if f.name.endswith(s)), "")
            out.append(ConfigEntry(f"{prefix}.{f.name}".lower()[:32], float(v), unit))
    return tuple(out[:64])


class QueryServer:
    def __init__(self, session: zenoh.Session, cfg: DaemonConfig,
                 answer: Callable[[str, QueryTopic], object]) -> None:
        self.cfg, self.answer = cfg, answer
        self.seq = 0
        self._qs = [session.declare_queryable(keys.key_query(a.name),
                                              lambda q, a=a.name: self._on_query(a, q))
                    for a in cfg.axes]

    def _on_query(self, axis: str, query: zenoh.Query) -> None:
        reply = self.reply(axis, query.payload.to_bytes() if query.payload is not None else b"")
        self.seq = (self.seq + 1) & 0xFFFF_FFFF
        query.reply(keys.key_query(axis), codec.encode(reply, self.seq))

    def reply(self, axis: str, data: bytes) -> object:
        try:
            env = codec.decode(data)
        except DecodeError as err:
            return ErrorReply(Reason.MALFORMED, None, 0, str(err).encode()[:200].decode(errors="ignore"))
        if type(env.message) is not Query:
            return ErrorReply(Reason.UNKNOWN_COMMAND, codec.message_type(env.message), env.seq,
                              "the query key accepts Query messages only")
        topic = env.message.topic
        if topic is QueryTopic.CONFIG:
            return ConfigReply(config_entries(self.cfg, self.cfg.axis(axis)))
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
