"""Command intake: bytes from the command keys → budgeted, decoded, checked, queued for the loop.

Never trusts its input: anything that does not decode, is not a command for that key, fails
the stateless checks or the replay guard is counted and answered with a COMMAND_REJECTED event;
nothing raises into zenoh. What the state allows is decided by the loop when it applies it.

Flood isolation, from the outside in:
- The trajectory and the control key of each axis each have their own subscriber with a
  bounded ring (``RING``, newest kept) and their own drain thread. A flood fills its ring
  inside zenoh, without Python and without the GIL the loop needs; the drain reads at most
  ``READS`` a second, so a flooded key costs the process bounded time and another axis (other
  rings, other threads) does not notice.
- What the drain reads is charged to the sender's session and to the axis (``budget``) before
  decoding; beyond either it is counted (``flood_dropped``) and dropped. The session id is
  the client's own choice, so its bucket bounds only a client that keeps it (a runaway
  script); the axis bucket bounds the whole intake. Zenoh tells a subscriber nothing the
  sender cannot choose (a sample's source info is set by its publisher; the authenticated
  identity stays in the router's access control), so there is no finer key to charge.
- EmergencyStop, Disable and Stop are never charged. Clients send them on ``cmd/safety``, whose
  ring the loop thread reads itself every cycle (``safety_tap``): no callback, queue or drain
  thread lies between the network and the cycle that applies them. Sent on another key they
  go to the loop's urgent queue, which is also applied ahead of every other command.

The loop takes at most 8 commands a cycle; an axis with ``INBOX_MAX`` queued is answered BUSY.
Rejection events beyond ``REJECT_EVENTS_PER_S`` are counted but not published.
"""
from __future__ import annotations

import struct
import threading
import time
from collections.abc import Callable

import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol.codec import TYPE_OF
from arcdrive.protocol.enums import EventKind, MessageType, Reason
from arcdrive.protocol.errors import CommandRejected, DecodeError
from arcdrive.protocol.header import HEADER, HEADER_SIZE, SCHEMA_VERSION
from arcdrive.protocol.layouts import ORIGIN
from arcdrive.protocol.messages import Event
from arcdrive.service.daemon.paced import drain_paced
from arcdrive.service.daemon.budget import COMMANDS_AXIS, COMMANDS_SESSION, Budget, Rate
from arcdrive.service.config.schema import IntakeConfig
from arcdrive.service.daemon.replay import ReplayGuard
from arcdrive.service.daemon.safety_tap import SafetyTap
from arcdrive.service.loop.runner import AxisSlot
from arcdrive.service.safety.validate import reason_of, validate
from arcdrive.service.streaming.outbox import Outbox

INBOX_MAX = 256               # queued commands per axis; the loop drains 8 a cycle (20,000/s)
REJECT_EVENTS_PER_S = 500     # rejection events published per second at most; all are counted
RING = 256                    # samples a command key's subscriber holds; beyond, the oldest go
READS = Rate(5000.0, 500)     # samples a drain thread reads per second (the rest stay in zenoh)
KEY_NAMES = ("cmd_safety", "cmd_control", "cmd_trajectory")
_SESSION = struct.Struct("<Q")    # Origin.session_id, right after the daemon_id


class Intake:
    def __init__(self, slots: dict[str, AxisSlot], outbox: Outbox | None,
                 now_s: Callable[[], float], daemon_id: int = 0,
                 intake: IntakeConfig = IntakeConfig()) -> None:
        self.slots, self.outbox, self.now_s = slots, outbox, now_s
        self.replay = ReplayGuard(daemon_id, intake.sessions_max, intake.session_idle_min_s)
        self.received = self.malformed = self.rejected = self.busy = 0
        self.events_suppressed = 0            # rejections counted but not published
        self._window_s, self._window_events = 0.0, 0
        self.flood_dropped = 0                # beyond a session's or the axis' budget, undecoded
        self.urgent = 0                       # safety commands queued ahead of the others
        self.queued = 0                       # other commands queued for the loop
        self._budgets = {a: Budget(COMMANDS_AXIS, COMMANDS_SESSION, time.monotonic()) for a in slots}
        self._lock = threading.Lock()
        self._subs: list = []
        self._taps: list[SafetyTap] = []
        self._keys: list[str] = []
        self._threads: list[threading.Thread] = []
        self._closing = threading.Event()

    def subscribe(self, session: zenoh.Session) -> None:
        self._session = session
        for axis, slot in self.slots.items():
            tap = SafetyTap(session, keys.key("cmd_safety", axis),
                            lambda data, axis=axis: self.admit_safety(axis, data))
            self._taps.append(tap)
            slot.safety = tap                 # read by the loop thread, every cycle
            for name in KEY_NAMES[1:]:
                key_expr = keys.key(name, axis)
                sub = session.declare_subscriber(key_expr, zenoh.handlers.RingChannel(RING))
                self._subs.append(sub)
                self._keys.append(key_expr)
                t = threading.Thread(target=self._drain, args=(axis, name, sub), daemon=True,
                                     name=f"intake-{axis}-{name}")
                self._threads.append(t)
                t.start()

    def admit_safety(self, axis: str, data: bytes) -> tuple[object, int] | None:
        """One payload of ``cmd/safety``, in the loop thread: (command, seq) to apply this
        cycle, or None (counted, answered with a rejection). Anything but a safety command is
        refused on its header alone, before decoding. The way in takes no lock another thread
        holds (the tap counts what it reads); only a refusal does, to be counted."""
        command, seq = _peek(data)
        if command not in keys.SAFETY:
            if command is None:
                with self._lock:
                    self.malformed += 1
            self._reject(axis, Reason.MALFORMED if command is None else Reason.UNKNOWN_COMMAND,
                         "not a command of this protocol" if command is None else
                         f"{command.name} is not accepted on {keys.key('cmd_safety', axis)}; "
                         "it takes EMERGENCY_STOP, DISABLE and STOP", command, seq)
            return None
        admitted = self._decode(axis, "cmd_safety", data, command, seq)
        if admitted is None or not self._valid(axis, *admitted):
            return None
        return admitted

    def _drain(self, axis: str, name: str, sub: zenoh.Subscriber) -> None:
        drain_paced(sub.recv, READS, self._closing,
                    lambda sample: self.on_bytes(axis, name, sample.payload.to_bytes()))

    def on_bytes(self, axis: str, key_name: str, data: bytes) -> None:
        """One payload from the network: budget, decode, key, replay guard, queue."""
        command, seq = _peek(data)
        with self._lock:
            self.received += 1
            if command not in keys.SAFETY and axis in self._budgets and not self._budgets[
                    axis].take(_peek_session(data), time.monotonic()):
                self.flood_dropped += 1
                return
        admitted = self._decode(axis, key_name, data, command, seq)
        if admitted is not None:
            self.submit(axis, *admitted)

    def _decode(self, axis: str, key_name: str, data: bytes, command: MessageType | None,
                seq: int) -> tuple[object, int] | None:
        """Decode, key and replay guard: (message, seq), or None (counted, answered)."""
        try:
            env = codec.decode(data)
        except DecodeError as err:
            with self._lock:
                self.malformed += 1
            self._reject(axis, Reason.MALFORMED, str(err), command, seq)
            return None
        kind = TYPE_OF.get(type(env.message))
        if kind not in keys.KEYS[key_name].types:
            self._reject(axis, Reason.UNKNOWN_COMMAND, f"{kind.name if kind else '?'} is not "
                         f"accepted on {keys.key(key_name, axis)}", kind, env.seq)
            return None
        refusal = self.replay.check(env.message.origin, env.seq, safety=kind in keys.SAFETY,
                                    t_s=time.monotonic())
        if refusal is not None:
            self._reject(axis, refusal[0], refusal[1], kind, env.seq)
            return None
        return env.message, env.seq

    def _valid(self, axis: str, message: object, seq: int) -> bool:
        """The stateless checks (``safety.validate``); a failure is answered with its reason."""
        try:
            validate(message, self.slots[axis].core.cfg.safety)
        except CommandRejected as err:
            self._reject(axis, reason_of(err), str(err), TYPE_OF.get(type(message)), seq)
            return False
        return True

    def submit(self, axis: str, message: object, seq: int = 0) -> bool:
        """Check and queue one command (the in-process entry, and the end of ``on_bytes``)."""
        slot = self.slots.get(axis)
        if slot is None or not self._valid(axis, message, seq):
            return False
        kind = TYPE_OF.get(type(message))
        if kind in keys.SAFETY:
            with self._lock:
                self.urgent += 1
            slot.urgent.put((message, seq))
            return True
        if slot.inbox.qsize() >= INBOX_MAX:
            with self._lock:
                self.busy += 1
            self._reject(axis, Reason.BUSY, f"{INBOX_MAX} commands are already queued for axis "
                         f"{axis}; send fewer (the loop takes 8 per cycle)", kind, seq)
            return False
        with self._lock:
            self.queued += 1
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
        """Every payload read from the network is counted once more, as one of:
        ``flood_dropped`` (beyond a budget, or skipped on the safety key: ``safety_skipped``;
        undecoded), ``rejected`` (answered with its reason;
        ``malformed`` and ``busy`` are parts of it), ``urgent`` or ``queued``. So ``received``
        equals their sum while no command is given in process (``submit``, the composer's
        benches: those add to ``urgent``, ``queued`` or ``rejected`` only). What zenoh's ring
        dropped before the drain read it is not received (zenoh keeps no count of it)."""
        read = sum(t.read for t in self._taps)          # the taps count in the loop thread
        taken = sum(t.taken for t in self._taps)
        skipped = sum(t.skipped for t in self._taps)
        with self._lock:
            return {"received": self.received + read, "malformed": self.malformed,
                    "rejected": self.rejected, "busy": self.busy,
                    "flood_dropped": self.flood_dropped + skipped,
                    "safety_skipped": skipped, "urgent": self.urgent + taken,
                    "queued": self.queued,
                    "replay_refused": self.replay.refused,
                    "sessions": self.replay.sessions,
                    "sessions_forgotten": self.replay.evicted,
                    "events_suppressed": self.events_suppressed}

    def close(self) -> None:
        """Wake each drain thread (a put only this session sees), join it, then undeclare:
        zenoh refuses to undeclare a subscriber while a thread waits in its ``recv``."""
        self._closing.set()
        for key_expr in self._keys:
            try:
                self._session.put(key_expr, b"", allowed_destination=zenoh.Locality.SESSION_LOCAL)
            except zenoh.ZError:
                pass                          # the session is closed: recv has ended already
        for t in self._threads:
            t.join(2.0)
        for slot in self.slots.values():
            slot.safety = None                # the loop reads no closed channel
        for tap in self._taps:
            tap.close()
        for sub in self._subs:
            try:
                sub.undeclare()
            except Exception:  # noqa: BLE001 - a closed session already undeclared it
                pass
        self._subs, self._keys, self._threads, self._taps = [], [], [], []


def _peek(data: bytes) -> tuple[MessageType | None, int]:
    """Type and seq from a header that may be garbage: for budgets and the rejection event."""
    if len(data) < HEADER_SIZE:
        return None, 0
    type_id, version, _, seq = HEADER.unpack_from(data)
    if version != SCHEMA_VERSION or type_id not in MessageType._value2member_map_:
        return None, 0                          # not even a header of ours: no seq to echo
    return MessageType(type_id), seq


def _peek_session(data: bytes) -> int:
    """Origin.session_id of an undecoded command (0 if too short): whose budget it spends."""
    if len(data) < HEADER_SIZE + ORIGIN.size:
        return 0
    return _SESSION.unpack_from(data, HEADER_SIZE + 8)[0]
