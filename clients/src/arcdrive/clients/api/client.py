"""``DriveClient``: commands, queries and stream subscriptions of one axis, over zenoh.

    with DriveClient("x", ZenohOptions.resolve(["tcp/127.0.0.1:7447"])) as drive:
        drive.enable()
        result = drive.move_p2p(0.1, v_max_m_s=0.5, a_max_m_s2=5.0, wait=True)
        print(result.report.final_e_m)

Every command waits for the daemon's Event that names it (message type and header seq) and
returns it when accepted; a rejection raises ``CommandRejected`` carrying the ``Reason`` name,
silence raises ``TransportTimeout``. Sequence numbers start at a random value so that two
clients commanding one axis cannot take each other's answers.

Replay protection: every command carries this client's random session id and the daemon run it
is meant for (``Status.daemon_id``, asked once before the first command), and its header seq
rises by one per command of the session, so the daemon applies each command once and refuses
a copy of it later. EmergencyStop, Disable and Stop go on ``cmd/safety`` at real-time priority,
and may be sent before the daemon is known.
"""
from __future__ import annotations

import dataclasses
import queue
import secrets
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import zenoh

from arcdrive.protocol import keys
from arcdrive.protocol.codec import decode, encode, message_type
from arcdrive.protocol.enums import ControlLaw, DriveState, EventKind, MessageType, QueryTopic
from arcdrive.protocol.errors import (
    CommandRejected, DecodeError, TransportError, TransportTimeout,
)
from arcdrive.protocol.header import SEQ_MAX
from arcdrive.protocol.messages import (
    BasisSpec, ClearFault, ConfigReply, Disable, EmergencyStop, Enable, ErrorReply, Estimates,
    Event, Hold, LawExtensions, Move, MoveSequence, Origin, Query, ResetEstimates, SelectLaw,
    Sinusoid, Status, Stop, Telemetry,
)
from arcdrive.clients.api.completion import (
    CompletionTracker, MoveReport, Trajectory, nominal_duration_s,
)
from arcdrive.clients.api.session import ZenohOptions, open_session
from arcdrive.clients.api.streams import Matched, Subscription
from arcdrive.clients.api.watch import TELEMETRY_STALE_S, Watch

REPLY_TIMEOUT_S = 2.0  # default wait for an Event or a query reply
DRIVE_POLL_S = 0.1     # wait_drive: between two status queries
_TRAJECTORY_TYPES = keys.KEYS["cmd_trajectory"].types
_COMMAND_KEYS = ("cmd_safety", "cmd_trajectory", "cmd_control", "drive_safety")
_EXPECTED_STREAM = {"telemetry": Telemetry, "estimates": Estimates, "events": Event,
                    "status": Status}


@dataclass(frozen=True, slots=True)
class MoveResult:
    """A trajectory command the daemon accepted, and (with ``wait``) how it went."""

    seq: int  # header seq the command was sent with
    accepted: Event  # the COMMAND_ACCEPTED event
    report: MoveReport | None = None  # None unless waited for


ZENOH_QUERY_TIMEOUT = b"Timeout"    # the error reply zenoh gives a get that nothing answered in time


def command_qos(name: str) -> dict[str, object]:
    """How a command key is published. Never dropped on the way out: zenoh's default for a
    put is to drop it when its priority's queue (2 batches) has had no room for 1 ms, which a
    loaded machine or a stalled CPU makes happen to the third of three quick puts; a command
    then waits for room instead (``BLOCK``, up to zenoh's ``wait_before_close``). The safety keys
    (the daemon's and the drive's own) also go first and unbatched."""
    qos: dict[str, object] = {"congestion_control": zenoh.CongestionControl.BLOCK}
    if name in ("cmd_safety", "drive_safety"):
        qos |= {"priority": zenoh.Priority.REAL_TIME, "express": True}
    return qos


class DriveClient:
    """A remote client of one axis of ``arcdrive serve``. Use it as a context manager."""

    def __init__(self, axis: str = "x", zenoh_options: ZenohOptions | None = None, *,
                 reply_timeout_s: float = REPLY_TIMEOUT_S,
                 telemetry_stale_s: float = TELEMETRY_STALE_S) -> None:
        """``telemetry_stale_s``: a waited-for move with no telemetry this long asks the
        daemon's Status (``Watch.until_done``) before it waits on."""
        self.axis = keys.check_axis(axis)
        self.reply_timeout_s = reply_timeout_s
        self.telemetry_stale_s = telemetry_stale_s
        self._options = zenoh_options or ZenohOptions.resolve()
        self._session: zenoh.Session | None = None
        self._closers: list[Callable[[], None]] = []
        self._publishers: dict[str, tuple[zenoh.Publisher, Matched]] = {}
        self.session_id = secrets.randbits(64) | 1   # never 0: 0 means "in process"
        self.daemon_id: int | None = None             # Status.daemon_id, asked before commanding
        self._seq = {name: secrets.randbelow(SEQ_MAX + 1) for name in ("command", "query")}
        self._seq_lock = threading.Lock()
        # the queues of the commands waiting for their answer: a tuple replaced whole (under
        # _queues_lock, by commands only), which the event callback reads without a lock, so
        # a flood of events (every session's answers come on one key) never holds up a put
        self._queues_lock = threading.Lock()
        self._event_queues: tuple[queue.Queue, ...] = ()
        self.put_monotonic_s: float | None = None     # time.monotonic() just before the last
                                                      # command's put; None until one is put

    # -- lifetime -------------------------------------------------------------------------
    def __enter__(self) -> DriveClient:
        self._session = open_session(self._options)
        try:
            events = Subscription(self._session, keys.key_events(self.axis), Event, self._on_event)
            self._closers.append(events.close)
            for name in _COMMAND_KEYS:
                pub = self._session.declare_publisher(keys.key(name, self.axis),
                                                      **command_qos(name))
                matched = Matched(pub)
                self._closers += [pub.undeclare, matched.close]
                self._publishers[name] = (pub, matched)
            self._querier = self._session.declare_querier(keys.key_query(self.axis))
            self._querier_matched = Matched(self._querier)
            self._closers += [self._querier.undeclare, self._querier_matched.close]
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Undeclare everything this client declared and close its session."""
        while self._closers:
            self._closers.pop()()
        if self._session is not None:
            self._session.close()
            self._session = None

    @property
    def session(self) -> zenoh.Session:
        if self._session is None:
            raise TransportError("DriveClient is not open: use it as `with DriveClient(...) as c`")
        return self._session

    # -- streams --------------------------------------------------------------------------
    def subscribe(self, stream: str, callback: Callable[[int, Any], None]) -> Subscription:
        """Decoded ``stream`` ("telemetry", "estimates", "events", "status") of this axis."""
        if stream not in _EXPECTED_STREAM:
            raise TransportError(f"no stream {stream!r}; use one of {', '.join(_EXPECTED_STREAM)}")
        return Subscription(self.session, keys.key(stream, self.axis), _EXPECTED_STREAM[stream],
                            callback)

    def subscribe_telemetry(self, callback: Callable[[int, Telemetry], None]) -> Subscription:
        return self.subscribe("telemetry", callback)

    def subscribe_estimates(self, callback: Callable[[int, Estimates], None]) -> Subscription:
        return self.subscribe("estimates", callback)

    def _on_event(self, seq: int, event: Event) -> None:
        for q in self._event_queues:          # the tuple of this instant (see __init__)
            q.put(("event", event))

    def _listen_events(self, q: queue.Queue) -> Callable[[], None]:
        with self._queues_lock:
            self._event_queues += (q,)

        def stop() -> None:
            with self._queues_lock:
                self._event_queues = tuple(w for w in self._event_queues if w is not q)
        return stop

    # -- commands -------------------------------------------------------------------------
    def command(self, message: Any, timeout_s: float | None = None) -> tuple[int, Event]:
        """Send one command; ``(seq, accepted event)``, CommandRejected or TransportTimeout."""
        type_id = message_type(message)
        name = ("cmd_safety" if type_id in keys.SAFETY else
                "cmd_trajectory" if type_id in _TRAJECTORY_TYPES else "cmd_control")
        if type_id not in keys.KEYS[name].types:
            raise TransportError(f"{type(message).__name__} is not a command")
        timeout_s = self.reply_timeout_s if timeout_s is None else timeout_s
        try:
            return self._command(message, type_id, name, timeout_s)
        except CommandRejected as err:
            if err.reason != "WRONG_DAEMON":
                raise
            self.daemon_id = None               # the daemon restarted: ask again, send once more
            return self._command(message, type_id, name, timeout_s)

    def _command(self, message: Any, type_id: MessageType, name: str,
                 timeout_s: float) -> tuple[int, Event]:
        pub, matched = self._publishers[name]
        deadline = time.monotonic() + timeout_s
        if not matched.event.wait(timeout_s):
            drive = self._stop_the_drive_alone(message) if name == "cmd_safety" else ""
            raise TransportTimeout(
                f"no daemon subscribes to {pub.key_expr} (waited {timeout_s:g} s): is "
                f"`arcdrive serve` running for axis {self.axis!r} on the endpoint you connect "
                f"to?{drive}")
        if self.daemon_id is None and name != "cmd_safety":
            self.status(max(deadline - time.monotonic(), 0.05))
        seq, payload = self._encoded(message)
        q: queue.Queue = queue.Queue()
        stop = self._listen_events(q)
        try:
            self.put_monotonic_s = time.monotonic()
            if name == "cmd_safety":          # the drive's own safety input first: it acts
                self._publishers["drive_safety"][0].put(payload)   # on it, with no daemon
            pub.put(payload)
            while True:
                remaining = deadline - time.monotonic()
                try:
                    _, item = q.get(timeout=remaining) if remaining > 0 else q.get_nowait()
                except queue.Empty:
                    raise TransportTimeout(
                        f"the daemon sent no COMMAND_ACCEPTED/REJECTED for {type_id.name} "
                        f"seq {seq} within {timeout_s:g} s") from None
                if _answers(item, type_id, seq):
                    break
        finally:
            stop()
        if item.kind == EventKind.COMMAND_REJECTED:
            raise CommandRejected(
                f"the daemon rejected {type_id.name} (seq {seq}): {item.reason.name}"
                + (f": {item.text}" if item.text else ""), reason=item.reason.name)
        return seq, item

    def _encoded(self, message: Any) -> tuple[int, bytes]:
        """The command from this session, with the next seq: ``(seq, payload)``."""
        seq = self._next_seq("command")
        return seq, encode(dataclasses.replace(
            message, origin=Origin(self.daemon_id or 0, self.session_id)), seq)

    def _stop_the_drive_alone(self, message: Any) -> str:
        """No daemon subscribes: a safety command still goes to the drive's own input, when a
        drive subscribes to it; what happened, for the error."""
        pub, matched = self._publishers["drive_safety"]
        if not matched.event.is_set():
            return f"; no drive subscribes to {pub.key_expr} either"
        payload = self._encoded(message)[1]
        self.put_monotonic_s = time.monotonic()
        pub.put(payload)
        return f"; it was put on {pub.key_expr}, which a drive takes itself"

    def _next_seq(self, name: str) -> int:
        with self._seq_lock:
            seq = self._seq[name]
            self._seq[name] = (seq + 1) & SEQ_MAX
        return seq

    def move(self, trajectory: Trajectory, *, wait: bool = False, timeout_s: float | None = None,
             wait_timeout_s: float | None = None) -> MoveResult:
        """Command a trajectory; with ``wait``, block until it ends and report it.

        ``wait_timeout_s`` bounds the wait for completion in wall time; without it the bound
        is twice the nominal duration plus 5 s of the loop's own time (a lockstep loop on a
        loaded machine runs slower than the wall clock). The report says completed only for a
        trajectory that ran to its end in OPERATION_ENABLED (``completion``); superseded, it
        says so (``completed=False``). A fault raised meanwhile raises DriveFault; the daemon's
        shutdown, a Disable, or an axis that never enabled raise TrajectoryAborted.
        """
        if not wait:
            seq, event = self.command(trajectory, timeout_s)
            return MoveResult(seq, event)
        watch = Watch()
        with self.subscribe_telemetry(watch.on_telemetry):
            stop_events = self._listen_events(watch.queue)
            try:
                seq, event = self.command(trajectory, timeout_s)
                tracker = CompletionTracker(trajectory)
                loop_limit = None
                if wait_timeout_s is None:
                    _, y_d_now = watch.snapshot()
                    expected = nominal_duration_s(trajectory, y_d_now if y_d_now is not None
                                                  else _farthest_start(trajectory))
                    loop_limit = 2.0 * expected + 5.0
                report = watch.until_done(tracker, event, seq, wait_timeout_s,
                                          keys.key_telemetry(self.axis), loop_limit,
                                          self.telemetry_stale_s, probe=self.status)
            finally:
                stop_events()
        return MoveResult(seq, event, report)

    def move_sine(self, amplitude_m: float, omega_rad_s: float, offset_m: float = 0.0,
                  duration_s: float = 10.0, **kw: Any) -> MoveResult:
        """y_d = offset_m + amplitude_m·sin(omega_rad_s·t) for duration_s, then hold."""
        return self.move(Sinusoid(float(amplitude_m), float(omega_rad_s), float(offset_m),
                                  float(duration_s)), **kw)

    def move_p2p(self, target_m: float, v_max_m_s: float, a_max_m_s2: float,
                 dwell_s: float = 0.0, **kw: Any) -> MoveResult:
        """Rest-to-rest move to target_m within the velocity and acceleration limits."""
        return self.move(Move(float(target_m), float(v_max_m_s), float(a_max_m_s2),
                              float(dwell_s)), **kw)

    def move_sequence(self, moves: tuple[Move, ...], **kw: Any) -> MoveResult:
        return self.move(MoveSequence(tuple(moves)), **kw)

    def stop(self, **kw: Any) -> MoveResult:
        """Stop the running trajectory with its deceleration limit, then hold."""
        return self.move(Stop(), **kw)

    def hold(self) -> Event:
        return self.command(Hold())[1]

    def enable(self) -> Event:
        return self.command(Enable())[1]

    def disable(self) -> Event:
        return self.command(Disable())[1]

    def select_law(self, law: ControlLaw | str) -> Event:
        if isinstance(law, str):
            try:
                law = ControlLaw[law.upper()]
            except KeyError:
                raise CommandRejected(f"no control law {law!r}; use one of "
                                      + ", ".join(m.name for m in ControlLaw), "invalid") from None
        return self.command(SelectLaw(law))[1]

    def reset_estimates(self) -> Event:
        return self.command(ResetEstimates())[1]

    def clear_fault(self) -> Event:
        return self.command(ClearFault())[1]

    def emergency_stop(self) -> Event:
        return self.command(EmergencyStop())[1]

    def augment(self, specs: tuple[BasisSpec, ...]) -> Event:
        """Replace the law extensions the axis runs (() clears them); the daemon accepts them
        while disabled or holding and persists them, else CommandRejected with the reason."""
        return self.command(LawExtensions(tuple(specs)))[1]

    # -- queries --------------------------------------------------------------------------
    def query(self, topic: QueryTopic, timeout_s: float | None = None) -> Status | ConfigReply | Estimates:
        """Ask the axis' queryable; the typed reply, CommandRejected (ErrorReply) or timeout."""
        timeout_s = self.reply_timeout_s if timeout_s is None else timeout_s
        deadline = time.monotonic() + timeout_s
        key_expr = keys.key_query(self.axis)
        if not self._querier_matched.event.wait(timeout_s):
            raise TransportTimeout(f"no daemon answers queries on {key_expr} (waited {timeout_s:g} "
                                   f"s): is `arcdrive serve` running for axis {self.axis!r}?")
        seq = self._next_seq("query")
        remaining = max(deadline - time.monotonic(), 0.05)
        replies = list(self.session.get(key_expr, payload=encode(Query(topic, self.session_id), seq),
                                        timeout=remaining))
        if not replies:
            raise TransportTimeout(f"no reply to the {topic.name} query on {key_expr} within "
                                   f"{timeout_s:g} s")
        reply = replies[0]
        raw = reply.ok.payload if reply.ok is not None else reply.err.payload
        try:
            message = decode(raw.to_bytes()).message
        except DecodeError as err:
            if reply.ok is None and raw.to_bytes() == ZENOH_QUERY_TIMEOUT:
                raise TransportTimeout(f"no reply to the {topic.name} query on {key_expr} within "
                                       f"{timeout_s:g} s (zenoh's timeout reply)") from None
            if reply.ok is None:
                raise CommandRejected(f"the {topic.name} query failed: "
                                      f"{raw.to_bytes()[:200]!r}", "internal") from err
            raise TransportError(f"the reply to the {topic.name} query does not decode: {err}") from err
        if isinstance(message, ErrorReply):
            raise CommandRejected(f"the daemon refused the {topic.name} query: {message.reason.name}"
                                  + (f": {message.text}" if message.text else ""),
                                  reason=message.reason.name)
        expected = {QueryTopic.STATUS: Status, QueryTopic.CONFIG: ConfigReply,
                    QueryTopic.ESTIMATES: Estimates, QueryTopic.EXTENSIONS: LawExtensions}[topic]
        if not isinstance(message, expected):
            raise TransportError(f"the {topic.name} query was answered with "
                                 f"{type(message).__name__}, not {expected.__name__}")
        return message

    def status(self, timeout_s: float | None = None) -> Status:
        """The axis' Status; also learns which daemon run answers (``daemon_id``)."""
        status: Status = self.query(QueryTopic.STATUS, timeout_s)  # type: ignore[assignment]
        self.daemon_id = status.daemon_id
        return status

    def wait_drive(self, timeout_s: float) -> Status:
        """Status once a drive answers on this axis (its state past NOT_READY), for a daemon
        and a drive started just before this client (``serve &``, ``twin &``); the daemon not
        answering yet is waited for too. TransportTimeout, naming what was missing."""
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            try:
                status = self.status(timeout_s=max(min(left, 2.0), 0.1))
            except TransportTimeout as err:
                if time.monotonic() >= deadline:
                    raise TransportTimeout(f"{err} ({timeout_s:g} s after this client started "
                                           "waiting for the daemon and its drive)") from None
                time.sleep(DRIVE_POLL_S)
                continue
            if status.state != DriveState.NOT_READY:
                return status
            if time.monotonic() >= deadline:
                raise TransportTimeout(f"no drive has answered on axis {self.axis!r} within "
                                       f"{timeout_s:g} s (the axis is NOT_READY): start the "
                                       "drive or twin, and check its link")
            time.sleep(DRIVE_POLL_S)

    def config(self, timeout_s: float | None = None) -> ConfigReply:
        return self.query(QueryTopic.CONFIG, timeout_s)  # type: ignore[return-value]

    def estimates(self, timeout_s: float | None = None) -> Estimates:
        return self.query(QueryTopic.ESTIMATES, timeout_s)  # type: ignore[return-value]

    def extensions(self, timeout_s: float | None = None) -> tuple[BasisSpec, ...]:
        """The law extensions the axis runs now."""
        return self.query(QueryTopic.EXTENSIONS, timeout_s).specs  # type: ignore[union-attr]


def _farthest_start(trajectory: Trajectory) -> float:
    """For a timeout bound before any telemetry: assume the move starts a metre away."""
    moves = getattr(trajectory, "moves", (trajectory,))
    target = getattr(moves[0], "target_m", 0.0)
    return target - 1.0


def _answers(event: Event, type_id: MessageType, seq: int) -> bool:
    return (event.kind in (EventKind.COMMAND_ACCEPTED, EventKind.COMMAND_REJECTED)
            and event.command == type_id and event.command_seq == seq)
