"""Command intake: bytes from the command keys → decoded, checked, queued for the loop.

Never trusts its input: anything that does not decode, is not a command for that key, or
fails the stateless checks is counted and answered with a COMMAND_REJECTED event; nothing
raises into zenoh. What the state allows is decided by the loop when it applies the command.

The loop takes at most ``COMMANDS_PER_CYCLE`` commands a cycle; a client that sends faster
than that finds the axis' queue full at ``INBOX_MAX`` and is answered BUSY (counted), so a
flood costs bounded memory and cannot stall the loop. Rejection events beyond
``REJECT_EVENTS_PER_S`` a second are counted but not published, so a flood of garbage cannot
crowd telemetry out of the publisher's queue. Payloads beyond ``INTAKE_PER_S`` a second
(burst ``INTAKE_BURST``) are counted and dropped before decoding: decoding and answering a
flood in zenoh's callbacks would otherwise hold the GIL the loop thread needs.
"""
from __future__ import annotations

import threading
import time
from collections.abc import Callable

from arcdrive.protocol import codec, keys
from arcdrive.protocol.codec import TYPE_OF
from arcdrive.protocol.enums import EventKind, MessageType, Reason
from arcdrive.protocol.errors import CommandRejected, DecodeError
from arcdrive.protocol.header import HEADER, HEADER_SIZE, SCHEMA_VERSION
from arcdrive.protocol.messages import Event
from arcdrive.service.loop.runner import AxisSlot
from arcdrive.service.safety.validate import reason_of, validate
from arcdrive.service.streaming.outbox import Outbox

INBOX_MAX = 256               # queued commands per axis; the loop drains 8 a cycle (20,000/s)
REJECT_EVENTS_PER_S = 500     # rejection events published per second at most; all are counted
INTAKE_PER_S = 2000           # payloads decoded per second, burst INTAKE_BURST; beyond: counted
INTAKE_BURST = 200            # and dropped undecoded, so a flood cannot take the loop's GIL time


class Intake:
    def __init__(self, slots: dict[str, AxisSlot], outbox: Outbox | None,
                 now_s: Callable[[], float]) -> None:
        self.slots, self.outbox, self.now_s = slots, outbox, now_s
        self.received = self.malformed = self.rejected = self.busy = 0
        self.events_suppressed = 0            # rejections counted but not published
        self._window_s, self._window_events = 0.0, 0
        self.flood_dropped = 0                # payloads beyond INTAKE_PER_S, never decoded
        self._tokens, self._tokens_s = float(INTAKE_BURST), time.monotonic()
        self._lock = threading.Lock()
        self._subs: list = []

    def subscribe(self, session) -> None:
        for axis in self.slots:
            for name in ("cmd_trajectory", "cmd_control"):
                self._subs.append(session.declare_subscriber(
                    keys.key(name, axis),
                    lambda sample, axis=axis, name=name: self.on_bytes(
                        axis, name, sample.payload.to_bytes())))

    def on_bytes(self, axis: str, key_name: str, data: bytes) -> None:
        with self._lock:
            self.received += 1
            now = time.monotonic()
            self._tokens = min(INTAKE_BURST, self._tokens + (now - self._tokens_s) * INTAKE_PER_S)
            self._tokens_s = now
            if self._tokens < 1.0:
                self.flood_dropped += 1
                return
            self._tokens -= 1.0
        try:
            env = codec.decode(data)
        except DecodeError as err:
            with self._lock:
                self.malformed += 1
            command, seq = _peek(data)
            self._reject(axis, Reason.MALFORMED, str(err), command, seq)
            return
        kind = TYPE_OF.get(type(env.message))
        if kind not in keys.KEYS[key_name].types:
            self._reject(axis, Reason.UNKNOWN_COMMAND, f"{kind.name if kind else '?'} is not "
                         f"accepted on {keys.key(key_name, axis)}", kind, env.seq)
            return
        self.submit(axis, env.message, env.seq)

    def submit(self, axis: str, message: object, seq: int = 0) -> bool:
        """Check and queue one command (the in-process entry, and the end of ``on_bytes``)."""
        slot = self.slots.get(axis)
        if slot is None:
            return False
        try:
            validate(message, slot.core.cfg.safety)
        except CommandRejected as err:
            self._reject(axis, reason_of(err), str(err), TYPE_OF.get(type(message)), seq)
            return False
        if slot.inbox.qsize() >= INBOX_MAX:
            with self._lock:
                self.busy += 1
            self._reject(axis, Reason.BUSY, f"{INBOX_MAX} commands are already queued for axis "
                         f"{axis}; send fewer (the loop takes 8 per cycle)",
                         TYPE_OF.get(type(message)), seq)
            return False
        slot.inbox.put((message, seq))
        return True

    def _reject(self, axis: str, reason: Reason, text: str, command: MessageType | None,
                seq: int) -> None:
        with self._lock:
            self.rejected += 1
            now = time.monotonic()
            if now - self._window_s >= 1.0:
                self._window_s, self._window_events = now, 0
            self._window_events += 1
            if self._window_events > REJECT_EVENTS_PER_S:
                self.events_suppressed += 1
                return
        if self.outbox is not None and axis in self.slots:
            self.outbox.offer("events", axis, Event(
                max(self.now_s(), 0.0), EventKind.COMMAND_REJECTED, reason=reason,
                command=command, command_seq=seq, text=text.encode()[:200].decode(errors="ignore")))

    def counters(self) -> dict[str, int]:
        with self._lock:
            return {"received": self.received, "malformed": self.malformed,
                    "rejected": self.rejected, "busy": self.busy,
                    "flood_dropped": self.flood_dropped,
                    "events_suppressed": self.events_suppressed}

    def close(self) -> None:
        for sub in self._subs:
            try:
                sub.undeclare()
            except Exception:  # noqa: BLE001 - a closed session already undeclared it
                pass
        self._subs = []


def _peek(data: bytes) -> tuple[MessageType | None, int]:
    """Type and seq from a header that may be garbage: for the rejection event only."""
    if len(data) < HEADER_SIZE:
        return None, 0
    type_id, version, _, seq = HEADER.unpack_from(data)
    if version != SCHEMA_VERSION or type_id not in MessageType._value2member_map_:
        return None, 0                          # not even a header of ours: no seq to echo
    return MessageType(type_id), seq
