"""Events, and the request/reply messages of queryables.

Anything sent to a queryable is answered with a typed reply (Status, ConfigReply, Estimates)
or with an ErrorReply; anything sent to a command key is answered with an Event.
"""
import re
from dataclasses import dataclass
from typing import ClassVar

from arcdrive.protocol import limits as X
from arcdrive.protocol.enums import EventKind, Fault, MessageType, QueryTopic, Reason
from arcdrive.protocol.fields import Ascii, Enum, Flags, Items, Text, integer, real, wire
from arcdrive.protocol.messages.streams import UNIT

CONFIG_KEY = re.compile(r"[a-z0-9_.]{1,32}")


@dataclass(frozen=True, slots=True)
class Event:
    """A fault raised/cleared (faults ≠ 0, command None, reason OK), a command accepted
    (reason OK) / rejected (reason ≠ OK), naming the command type and seq, or the daemon's
    SHUTDOWN (faults NONE, command None, reason OK)."""

    t_s: float = real("s", 0.0, X.TIME_MAX_S, "loop time")
    kind: EventKind = wire(Enum("B", EventKind, "what happened"))
    reason: Reason = wire(Enum("B", Reason, "why a command was refused (OK otherwise)"),
                          Reason.OK)
    faults: Fault = wire(Flags("I", Fault, "faults raised or cleared (or active, for a "
                               "rejection)"), Fault.NONE)
    command: MessageType | None = wire(Enum("B", MessageType, "type of the command answered",
                                            optional=True), None)
    command_seq: int = integer("I", "header seq of the command answered", default=0)
    text: str = wire(Text(X.TEXT_BYTES_MAX, "short human text"), "")


@dataclass(frozen=True, slots=True)
class Query:
    WIRE_ORDER: ClassVar = ("session_id", "topic")

    topic: QueryTopic = wire(Enum("B", QueryTopic, "what is asked for"))
    session_id: int = integer("Q", "the asking client's session (query budgets); 0 in process",
                              default=0)


@dataclass(frozen=True, slots=True)
class ConfigEntry:
    key: str = wire(Ascii(X.CONFIG_KEY_BYTES, CONFIG_KEY, "config key",
                          note="unique in the message"))
    value: float = real("unit", -X.THETA_ABS_MAX, X.THETA_ABS_MAX, "its value")
    unit: str = wire(Ascii(X.NAME_BYTES, UNIT, "unit of value", note='"" = dimensionless'))


@dataclass(frozen=True, slots=True)
class ConfigReply:
    entries: tuple[ConfigEntry, ...] = wire(Items(
        ConfigEntry, "B", 0, X.CONFIG_ENTRIES_MAX, "entries, keys unique"))


@dataclass(frozen=True, slots=True)
class ErrorReply:
    """The typed error a queryable answers with; reason is never OK."""

    reason: Reason = wire(Enum("B", Reason, "what was wrong", note="never OK"))
    request: MessageType | None = wire(Enum("B", MessageType, "type of the request; 0 if it did "
                                            "not decode", optional=True), None)
    request_seq: int = integer("I", "header seq of the request", default=0)
    text: str = wire(Text(X.TEXT_BYTES_MAX, "short human text"), "")
