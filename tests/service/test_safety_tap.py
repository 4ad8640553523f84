"""The stop path: EmergencyStop, Disable and Stop on ``cmd/safety`` are read from
zenoh by the loop thread itself, so no other daemon thread can hold a stop up, a flood of the
safety key cannot push a stop out of the loop's sight (every pending payload is looked at,
the strongest stop admitted first), and anything but a stop on that key is refused on its
header."""
from __future__ import annotations

import contextlib
import functools
import threading

import pytest
from zenoh_peer import peer_session, until

from arcdrive.clients.api.client import command_qos
from arcdrive.protocol import codec, keys
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import EventKind, Fault, MessageType, Reason
from arcdrive.service.daemon.intake import Intake
from arcdrive.protocol.safety import STRENGTH
from arcdrive.service.daemon.safety_tap import (ADMITS_PER_CYCLE, REFUSALS_ANSWERED,
                                                SafetyTap)
from arcdrive.service.loop.clock import MonotonicClock
from arcdrive.twin import Stage

from loop_rig import config, drain, inprocess_loop
from netports import free_port
from arcdrive.service.streaming.outbox import Outbox

D = 0x5AFE


_until = functools.partial(until, every_s=0.002)   # stops land within ms: look often


@pytest.fixture
def daemon_side():
    """A lockstep loop on the in-process twin with the intake on a listening session, and a
    client session connected to it; the loop runs in its own thread until the test ends."""
    ep = f"tcp/127.0.0.1:{free_port()}"
    cfg = config()
    outbox = Outbox(1_000_000)
    loop, slot = inprocess_loop(cfg, Stage(), MonotonicClock(), outbox)
    intake = Intake({"x": slot}, outbox, lambda: loop.n * cfg.loop.period_s, daemon_id=D)
    hub = peer_session(listen=[ep])
    client = None
    stop = threading.Event()
    runner = threading.Thread(target=loop.run, args=(stop,), name="test-loop")
    try:
        intake.subscribe(hub)
        client = peer_session(connect=[ep])
        runner.start()
        assert _until(lambda: loop.running.is_set())
        yield intake, slot, client, outbox
    finally:
        stop.set()
        if runner.is_alive():
            runner.join(10.0)
        intake.close()
        for s in (client, hub):
            if s is not None:
                s.close()


def _publisher(client, axis="x"):
    pub = client.declare_publisher(keys.key("cmd_safety", axis), **command_qos("cmd_safety"))
    assert _until(lambda: pub.matching_status.matching), "the daemon's safety key is not matched"
    return pub


def test_a_stop_is_applied_while_another_daemon_thread_holds_the_intake(daemon_side):
    intake, slot, client, outbox = daemon_side
    pub = _publisher(client)
    with intake._lock:                   # as a drain thread preempted mid-count would
        pub.put(codec.encode(m.EmergencyStop(m.Origin(D, 7)), 1))
        applied = _until(lambda: bool(slot.core.faults & Fault.EMERGENCY_STOP), 5.0)
    assert applied, "the stop waited for a lock of the intake's other threads"
    events: list = []                    # its event goes out with the cycle's streams: wait
    _until(lambda: (events.extend(e for _, _, e in drain(outbox) if isinstance(e, m.Event)
                                  and e.command is MessageType.EMERGENCY_STOP), bool(events))[1])
    assert [e.kind for e in events] == [EventKind.COMMAND_ACCEPTED]
    assert intake.counters()["urgent"] == 1 and intake.counters()["received"] == 1


def test_a_replayed_stop_and_a_foreign_command_on_the_safety_key_are_refused(daemon_side):
    """Five puts in a row, as the client publishes them (``command_qos``). With zenoh's default
    (drop after 1 ms without room in the 2-batch queue) fewer than 5 answers came twice in
    bare-clone runs under the suite's load."""
    intake, slot, client, outbox = daemon_side
    pub = _publisher(client)
    stop = codec.encode(m.Disable(m.Origin(D, 9)), 5)
    pub.put(stop)
    pub.put(stop)                                              # the same bytes again
    pub.put(codec.encode(m.Enable(m.Origin(D, 9)), 6))         # not a stop: header only
    pub.put(b"\x00" * 3)                                       # not even a header
    pub.put(codec.encode(m.EmergencyStop(m.Origin(D, 9)), 7))  # control: the next one is taken

    def answers():
        return [e for _, _, e in drain(outbox) if isinstance(e, m.Event)
                and e.kind in (EventKind.COMMAND_ACCEPTED, EventKind.COMMAND_REJECTED)]
    got: list = []
    assert _until(lambda: (got.extend(answers()), len(got) >= 5)[1]), \
        [(e.command_seq, e.kind.name, e.reason) for e in got]
    # refusals are published by the intake at once, acceptances with the cycle's streams
    summary = sorted((e.command_seq, e.command or 0, e.kind, e.reason) for e in got)
    A, R = EventKind.COMMAND_ACCEPTED, EventKind.COMMAND_REJECTED
    assert summary == [(0, 0, R, Reason.MALFORMED),
                       (5, MessageType.DISABLE, A, Reason.OK),
                       (5, MessageType.DISABLE, R, Reason.REPLAYED),
                       (6, MessageType.ENABLE, R, Reason.UNKNOWN_COMMAND),
                       (7, MessageType.EMERGENCY_STOP, A, Reason.OK)]
    assert any("EMERGENCY_STOP, DISABLE and STOP" in e.text for e in got)
    assert intake.counters()["malformed"] == 1


@contextlib.contextmanager
def _tapped():
    """A tap on this session's own safety key whose admission takes every stop (and records
    what it was asked): (session, tap, what admit saw)."""
    hub = peer_session(listen=[f"tcp/127.0.0.1:{free_port()}"])
    seen: list[bytes] = []
    tap = SafetyTap(hub, keys.key("cmd_safety", "x"), lambda data: seen.append(data) or (
        (data[0], 0) if data[0] in STRENGTH else None))
    try:
        yield hub, tap, seen
    finally:
        tap.close()
        hub.close()


def test_every_pending_payload_is_looked_at_and_the_strongest_stop_comes_first():
    """A flood of the safety key leaves a stop in the ring behind and in front of it: one call
    finds it among all of them (before, 4 payloads a cycle were read and the ring's 64 newest
    kept, so a stop under a flood was pushed out unread)."""
    with _tapped() as (hub, tap, seen):
        key = keys.key("cmd_safety", "x")
        flood = codec.encode(m.Enable(m.Origin(D, 3)), 1)           # not a stop
        stop = codec.encode(m.Stop(m.Origin(D, 3)), 2)
        estop = codec.encode(m.EmergencyStop(m.Origin(D, 3)), 3)
        for p in [flood] * 500 + [stop, estop] + [flood] * 500:
            hub.put(key, p)                               # this session's own subscriber
        assert _until(lambda: tap.arrived >= 1002)        # zenoh's delivery, then the cycle
        taken, calls = [], 0
        while tap.read < 1002 and calls < 1002:
            taken += tap()
            calls += 1
        assert sorted(taken) == [(MessageType.STOP, 0), (MessageType.EMERGENCY_STOP, 0)]
        if calls == 1:
            assert taken[0] == (MessageType.EMERGENCY_STOP, 0)   # one cycle: strongest first
        assert tap.read == 1002 and tap.taken == 2
        assert tap.skipped + seen.count(flood) == 1000       # counted, or answered ...
        assert seen.count(flood) <= REFUSALS_ANSWERED * calls   # ... a few a cycle
        assert tap() == []


def test_a_burst_of_non_stops_bigger_than_any_queue_never_pushes_a_stop_out():
    """zenoh hands a congested link's backlog over in bursts of thousands: 10,000 non-stops
    behind an EmergencyStop, all before the loop's next cycle. A ring that held both (4,096,
    the oldest out first) lost the stop so; sorted by kind on arrival, it is taken."""
    with _tapped() as (hub, tap, seen):
        key = keys.key("cmd_safety", "x")
        flood = codec.encode(m.ResetEstimates(m.Origin(D, 3)), 1)   # not a stop
        estop = codec.encode(m.EmergencyStop(m.Origin(D, 3)), 2)
        for p in [flood] * 100 + [estop] + [flood] * 10_000:
            hub.put(key, p)
        assert _until(lambda: tap.arrived >= 10_101)
        assert tap() == [(MessageType.EMERGENCY_STOP, 0)]
        assert tap.read == 10_101 and tap.taken == 1
        assert seen.count(flood) == REFUSALS_ANSWERED             # answered, the rest counted
        assert tap.skipped == 10_100 - REFUSALS_ANSWERED


def test_a_refused_stop_lets_the_next_in_and_those_beyond_the_cycles_admissions_are_counted():
    ep = f"tcp/127.0.0.1:{free_port()}"
    hub = peer_session(listen=[ep])
    seen: list[bytes] = []
    replayed = codec.encode(m.EmergencyStop(m.Origin(D, 3)), 1)
    tap = SafetyTap(hub, keys.key("cmd_safety", "x"), lambda data: seen.append(data) or (
        None if data == replayed else (data, 0)))           # the guard refuses the copy
    try:
        payloads = [codec.encode(m.Disable(m.Origin(D, 3)), s) for s in range(2, 12)]
        for p in [replayed] + payloads:
            hub.put(keys.key("cmd_safety", "x"), p)
        assert _until(lambda: tap.arrived >= len(payloads) + 1)
        taken = tap()
        assert [d for d, _ in taken] == payloads[:ADMITS_PER_CYCLE]   # in arrival order
        assert seen[0] == replayed
        assert tap.skipped == len(payloads) - ADMITS_PER_CYCLE and tap.read == len(payloads) + 1
        assert tap() == []
    finally:
        tap.close()
        hub.close()


class _Session:
    """Stands in for zenoh: ``deliver`` is what its receiving thread does with a payload."""

    def declare_subscriber(self, key_expr, callback):
        self.deliver = lambda data: callback(type("S", (), {"payload": type(
            "P", (), {"to_bytes": lambda _self: data})()})())
        return type("Sub", (), {"undeclare": lambda _self: None})()


def test_a_payload_that_arrives_while_a_cycle_answers_waits_for_the_next_cycle():
    """zenoh's thread appends while the loop thread answers this cycle's non-stops: the
    newcomer is answered at the next call, not dropped with what the cycle left unanswered
    (so a malformed payload put among a client's stops went without its refusal, in a bare
    clone under the suite's load)."""
    session, seen = _Session(), []
    late = b"\x00\x00\x00"                                  # not even a header

    def admit(data):
        seen.append(data)
        if len(seen) == 1:
            session.deliver(late)             # arrives during this cycle's answers
        return None
    tap = SafetyTap(session, keys.key("cmd_safety", "x"), admit)
    enable = codec.encode(m.Enable(m.Origin(D, 9)), 6)
    session.deliver(enable)
    assert tap() == [] and seen == [enable]
    assert tap() == [] and seen == [enable, late]          # the next cycle answers it
    assert tap.read == 2 and tap.skipped == 0
    for s in range(5):                                     # beyond REFUSALS_ANSWERED a
        session.deliver(codec.encode(m.Enable(m.Origin(D, 9)), 10 + s))   # cycle: counted
    assert tap() == [] and len(seen) == 2 + REFUSALS_ANSWERED
    assert tap.skipped == 5 - REFUSALS_ANSWERED and tap() == [] and tap.skipped == 5 - REFUSALS_ANSWERED
