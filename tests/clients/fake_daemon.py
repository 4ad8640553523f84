"""A small stand-in for ``arcdrive serve`` that speaks the real protocol over a real zenoh session.

It is not a controller: the "measured" position follows y_d with a fixed lag-free error, so a
test knows exactly what telemetry to expect. What it does do like the daemon:
- answers every command on cmd/trajectory and cmd/control with COMMAND_ACCEPTED or
  COMMAND_REJECTED + Reason (moves while disabled, beyond the stroke, too fast);
- runs the trajectory in loop time (cycle × 0.4 ms) and flags TRAJECTORY_ACTIVE while it runs;
- publishes Telemetry batches (N samples, header seq +1 per batch) and Estimates;
- answers the query queryable with Status / ConfigReply / Estimates or an ErrorReply.

Two ways to drive it: ``start_loop()`` runs a paced loop thread (for moves), or the test calls
``publish_batches(k, drop=...)`` itself (for recording with deliberate sequence gaps).
"""
from __future__ import annotations

import dataclasses
import json
import math
import threading
from types import SimpleNamespace
from dataclasses import dataclass, field

import zenoh

from arcdrive.protocol import keys
from arcdrive.protocol.codec import decode, encode, message_type
from arcdrive.protocol.enums import (
    ControlLaw, DriveState, EventKind, Fault, MessageType, QueryTopic, Reason, SampleFlags,
)
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import (
    IN_PROCESS, PAPER_THETA, ClearFault, ConfigEntry, ConfigReply, Disable, EmergencyStop, Enable,
    ErrorReply, Estimates, Event, Hold, LoopStats, Move, MoveSequence, Query, ResetEstimates,
    SelectLaw, Sinusoid, Status, Stop, Telemetry, TelemetrySample, ThetaEntry, LawExtensions,
)
from arcdrive.service.trajectory import Move as PlannedMove
from arcdrive.service.trajectory import MoveSequence as PlannedSequence

PERIOD_S = 0.0004  # 2.5 kHz, the paper's T_s
STROKE_M = 0.19
V_MAX_M_S = 2.0
ERROR_M = 1.0e-6  # the fixed tracking error the fake "plant" shows
# θ̂ the fake publishes: value_k = base + k * step, inside [min, max]
THETA_BASE = (0.06, 0.25, 0.06, 0.01, -0.01, 0.005, -0.005, 0.002, -0.002, 0.0)
THETA_STEP = 1.0e-4
THETA_BOUNDS = ((0.02, 0.2), (0.0, 1.0), (0.0, 0.2)) + ((-0.05, 0.05),) * 6 + ((-1.0, 1.0),)


def peer_config(port: int) -> zenoh.Config:
    c = zenoh.Config()
    c.insert_json5("mode", json.dumps("peer"))
    c.insert_json5("scouting/multicast/enabled", "false")
    c.insert_json5("scouting/gossip/enabled", "false")
    c.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    return c


def theta_at(k: int) -> tuple[ThetaEntry, ...]:
    return tuple(ThetaEntry(name, unit, THETA_BASE[i] + k * THETA_STEP, *THETA_BOUNDS[i])
                 for i, (name, unit) in enumerate(PAPER_THETA))


@dataclass
class FakeDaemon:
    port: int
    axis: str = "x"
    batch_n: int = 50
    estimates_every: int = 2  # one Estimates per this many Telemetry batches
    pace_s: float = 0.005  # wall time per batch in the loop thread (4× faster than real time)
    query_mode: str = "answer"  # "answer", "error" (ErrorReply), "silent" (never replies), or
                                # "timeout" (zenoh's error reply a router gives a get nothing
                                # answered in time)
    commands: list = field(default_factory=list)  # decoded commands, in arrival order
    origins: list = field(default_factory=list)  # (Origin, header seq) of each command
    published_estimates: list = field(default_factory=list)  # (seq, Estimates)

    def __post_init__(self) -> None:
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.cycle = 0
        self.tel_seq = 0
        self.est_seq = 0
        self.ev_seq = 0
        self.enabled = False
        self.faults = Fault.NONE
        self.law = ControlLaw.DCARC1
        self.extensions = ()
        self.y_d = 0.0
        self._traj = None  # (t_start, planned) with planned.sample(t) / duration_s
        self.subscriber_seen = threading.Event()

    # -- lifetime ---------------------------------------------------------------------------
    def __enter__(self) -> FakeDaemon:
        self.session = zenoh.open(peer_config(self.port))
        s, a = self.session, self.axis
        self._tel = s.declare_publisher(keys.key_telemetry(a),
                                        congestion_control=zenoh.CongestionControl.BLOCK)
        self._est = s.declare_publisher(keys.key_estimates(a),
                                        congestion_control=zenoh.CongestionControl.BLOCK)
        self._ev = s.declare_publisher(keys.key_events(a),
                                       congestion_control=zenoh.CongestionControl.BLOCK)
        self._subs = [s.declare_subscriber(keys.key_cmd_trajectory(a), self._on_command),
                      s.declare_subscriber(keys.key_cmd_control(a), self._on_command),
                      s.declare_subscriber(keys.key_cmd_safety(a), self._on_command)]
        self._queryable = s.declare_queryable(keys.key_query(a), self._on_query)
        self.estimates_subscriber_seen = threading.Event()
        self._matching = [
            pub.declare_matching_listener(
                lambda st, ev=ev: ev.set() if st.matching else ev.clear())
            for pub, ev in ((self._tel, self.subscriber_seen),
                            (self._est, self.estimates_subscriber_seen))]
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_loop()
        for listener in self._matching:
            listener.undeclare()
        self.session.close()

    def wait_for_telemetry_subscriber(self, timeout_s: float = 5.0, estimates: bool = False) -> None:
        """Block until a client subscribes to telemetry (and estimates): an event, not a sleep."""
        if not self.subscriber_seen.wait(timeout_s):
            raise TimeoutError(f"nobody subscribed to telemetry within {timeout_s} s")
        if estimates and not self.estimates_subscriber_seen.wait(timeout_s):
            raise TimeoutError(f"nobody subscribed to estimates within {timeout_s} s")

    # -- the loop ---------------------------------------------------------------------------
    def start_loop(self) -> None:
        self._thread = threading.Thread(target=self._run, name="fake-daemon-loop", daemon=True)
        self._thread.start()

    def stop_loop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            assert not self._thread.is_alive(), "fake daemon loop did not stop"
            self._thread = None

    def _run(self) -> None:
        for _ in range(200_000):  # bounded: ~17 min of wall time at the default pace
            if self._stop.wait(self.pace_s):
                return
            self.publish_batches(1)

    def publish_batches(self, count: int, drop: frozenset[int] = frozenset()) -> None:
        """Advance ``count`` batches; a batch whose seq is in ``drop`` is computed, not sent."""
        for _ in range(count):
            with self._lock:
                samples = tuple(self._sample() for _ in range(self.batch_n))
                seq = self.tel_seq
                self.tel_seq += 1
            if seq not in drop:
                self._tel.put(encode(Telemetry(samples), seq))
            if seq % self.estimates_every == self.estimates_every - 1:
                self._publish_estimates(samples[-1].t_s)

    def _sample(self) -> TelemetrySample:
        t = self.cycle * PERIOD_S
        flags = SampleFlags.ENABLED if self.enabled else SampleFlags.NONE
        if self.faults:
            flags |= SampleFlags.FAULT
        if self._traj is not None:
            t0, planned = self._traj
            if t - t0 >= planned.duration_s:
                self.y_d = planned.sample(planned.duration_s).y_m
                self._traj = None
            else:
                self.y_d = planned.sample(t - t0).y_m
                flags |= SampleFlags.TRAJECTORY_ACTIVE
        e = ERROR_M if self.enabled else 0.0
        u = 0.5 * math.sin(2 * math.pi * self.y_d / 0.06)
        sample = TelemetrySample(self.cycle, t, self.y_d, self.y_d + e, e, u, 400.0 * e, flags)
        self.cycle += 1
        return sample

    def _publish_estimates(self, t_s: float) -> None:
        est = Estimates(t_s, theta_at(self.est_seq))
        self.published_estimates.append((self.est_seq, est))
        self._est.put(encode(est, self.est_seq))
        self.est_seq += 1

    # -- commands ---------------------------------------------------------------------------
    def _on_command(self, sample: zenoh.Sample) -> None:
        try:
            env = decode(sample.payload.to_bytes())
        except DecodeError as err:
            self._event(EventKind.COMMAND_REJECTED, Reason.MALFORMED, None, 0, str(err)[:200])
            return
        msg = env.message
        with self._lock:
            self.origins.append((msg.origin, env.seq))     # what replay protection reads
            msg = dataclasses.replace(msg, origin=IN_PROCESS)
            self.commands.append(msg)
            reason, text = self._apply(msg)
        kind = EventKind.COMMAND_ACCEPTED if reason == Reason.OK else EventKind.COMMAND_REJECTED
        self._event(kind, reason, message_type(msg), env.seq, text)

    def _apply(self, msg: object) -> tuple[Reason, str]:
        t = self.cycle * PERIOD_S
        if isinstance(msg, Enable):
            if self.faults:
                return Reason.FAULT_ACTIVE, "clear the fault first"
            self.enabled = True
        elif isinstance(msg, Disable):
            self.enabled, self._traj = False, None
        elif isinstance(msg, (EmergencyStop,)):
            self.enabled, self._traj, self.faults = False, None, self.faults | Fault.EMERGENCY_STOP
        elif isinstance(msg, ClearFault):
            self.faults = Fault.NONE
        elif isinstance(msg, SelectLaw):
            if self.enabled:
                return Reason.NOT_ALLOWED_IN_STATE, "select a law while disabled"
            self.law = msg.law
        elif isinstance(msg, LawExtensions):
            self.extensions = msg.specs
        elif isinstance(msg, ResetEstimates):
            pass
        elif isinstance(msg, (Hold, Stop)):
            if self.faults:  # as the real daemon: a trajectory command needs a healthy axis
                return Reason.FAULT_ACTIVE, f"faults active: {self.faults.name}"
            self._traj = None
        elif isinstance(msg, (Move, MoveSequence)):
            if not self.enabled:
                return Reason.NOT_ALLOWED_IN_STATE, "enable the drive before a move"
            moves = (msg,) if isinstance(msg, Move) else msg.moves
            for m in moves:
                if abs(m.target_m) > STROKE_M:
                    return Reason.OUT_OF_STROKE, f"target {m.target_m} m beyond ±{STROKE_M} m"
                if m.v_max_m_s > V_MAX_M_S:
                    return Reason.INFEASIBLE, f"v_max {m.v_max_m_s} m/s beyond {V_MAX_M_S} m/s"
            planned = PlannedSequence(self.y_d, [PlannedMove(m.target_m, m.v_max_m_s, m.a_max_m_s2,
                                                             m.dwell_s) for m in moves],
                                      initial_dwell_s=0.0)
            self._traj = (t, planned)
        elif isinstance(msg, Sinusoid):
            if not self.enabled:
                return Reason.NOT_ALLOWED_IN_STATE, "enable the drive before a move"
            self._traj = (t, _Sine(msg, self.y_d))
        else:
            return Reason.UNKNOWN_COMMAND, type(msg).__name__
        return Reason.OK, ""

    def _event(self, kind: EventKind, reason: Reason, command: MessageType | None, seq: int,
               text: str, faults: Fault = Fault.NONE) -> None:
        with self._lock:
            ev_seq, self.ev_seq = self.ev_seq, self.ev_seq + 1
            t = self.cycle * PERIOD_S
        self._ev.put(encode(Event(t, kind, reason, faults, command, seq, text), ev_seq))

    def raise_fault(self, fault: Fault) -> None:
        with self._lock:
            self.faults |= fault
            self.enabled, self._traj = False, None
        self._event(EventKind.FAULT_RAISED, Reason.OK, None, 0, fault.name or "", fault)

    # -- queries ----------------------------------------------------------------------------
    def _on_query(self, query: zenoh.Query) -> None:
        if self.query_mode == "silent":
            return
        if self.query_mode == "timeout":
            query.reply_err(b"Timeout")
            return
        try:
            env = decode(query.payload.to_bytes() if query.payload is not None else b"")
            if not isinstance(env.message, Query):
                raise DecodeError(f"{type(env.message).__name__} is not a Query")
        except DecodeError as err:
            query.reply(query.key_expr, encode(ErrorReply(Reason.MALFORMED, None, 0, str(err)[:200])))
            return
        topic = env.message.topic
        if self.query_mode == "error":
            reply = ErrorReply(Reason.UNSUPPORTED, MessageType.QUERY, env.seq, "not in this build")
        elif topic == QueryTopic.STATUS:
            with self._lock:
                t = self.cycle * PERIOD_S
                state = (DriveState.FAULT if self.faults else DriveState.OPERATION_ENABLED
                         if self.enabled else DriveState.SWITCH_ON_DISABLED)
                reply = Status(t, state, self.faults, self.law,
                               LoopStats(PERIOD_S, 2.0e-6, 0, 0, self.cycle))
        elif topic == QueryTopic.CONFIG:
            reply = ConfigReply((ConfigEntry("stroke.max_m", STROKE_M, "m"),))
        elif topic == QueryTopic.EXTENSIONS:
            reply = LawExtensions(self.extensions)
        else:
            reply = Estimates(self.cycle * PERIOD_S, theta_at(self.est_seq))
        query.reply(query.key_expr, encode(reply, env.seq))


class _Sine:
    """y_d = offset + amplitude·sin(ω t), like Sinusoid says (no start-up smoothing here)."""

    def __init__(self, cmd: Sinusoid, y0: float) -> None:
        self.cmd, self.duration_s = cmd, cmd.duration_s

    def sample(self, t: float) -> SimpleNamespace:
        c = self.cmd
        return SimpleNamespace(y_m=c.offset_m + c.amplitude_m * math.sin(c.omega_rad_s * t))
