"""Events, and the request/reply messages of queryables.

Anything sent to a queryable is answered with a typed reply (Status, ConfigReply, Estimates)
or with an ErrorReply; anything sent to a command key is answered with an Event.
"""
from dataclasses import dataclass

from arcdrive.protocol.enums import EventKind, Fault, MessageType, QueryTopic, Reason


@dataclass(frozen=True, slots=True)
class Event:
    """A fault raised/cleared (faults ≠ 0, command None, reason OK) or a command
    accepted (reason OK) / rejected (reason ≠ OK), naming the command type and seq."""

    t_s: float
    kind: EventKind
    reason: Reason = Reason.OK
    faults: Fault = Fault.NONE
    command: MessageType | None = None
    command_seq: int = 0  # header seq of the command this answers, u32
    text: str = ""  # short human text, UTF-8, at most TEXT_BYTES_MAX bytes


@dataclass(frozen=True, slots=True)
class Query:
    topic: QueryTopic
    session_id: int = 0  # u64, the asking client's session (query budgets); 0 = in process


@dataclass(frozen=True, slots=True)
class ConfigEntry:
    key: str  # [a-z0-9_.]{1,32}
    value: float
    unit: str  # printable ASCII, at most 16 bytes ("" for dimensionless)


@dataclass(frozen=True, slots=True)
class ConfigReply:
    entries: tuple[ConfigEntry, ...]  # 0 … CONFIG_ENTRIES_MAX, keys unique


@dataclass(frozen=True, slots=True)
class ErrorReply:
    """The typed error a queryable answers with; reason is never OK."""

    reason: Reason
    request: MessageType | None = None  # type of the request, None if it did not decode
    request_seq: int = 0
    text: str = ""
