"""A command's put waits for nothing the client's event stream does: every session's answers
come on the axis's one event key, and a client under a flood of them (another session's
refusals) delivers each one to the waiting commands on zenoh's thread. That delivery never
holds a lock the put needs, so an EmergencyStop reaches zenoh while an event is mid-delivery,
and the client says when it handed it over (``put_monotonic_s``); its answer is delivered
once the event before it is."""
from __future__ import annotations

import queue
import threading
import time

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.protocol.enums import EventKind, MessageType
from arcdrive.protocol.messages import EmergencyStop, Event


class _HeldQueue(queue.Queue):
    """A waiting command's queue whose delivery blocks until released."""

    def __init__(self) -> None:
        super().__init__()
        self.entered, self.release = threading.Event(), threading.Event()

    def put(self, item, block=True, timeout=None) -> None:
        self.entered.set()
        self.release.wait(20.0)
        super().put(item, block, timeout)


def test_an_emergency_stop_is_put_while_an_event_is_being_delivered(daemon, endpoint):
    with DriveClient("x", ZenohOptions.resolve([endpoint], env={}, connect_timeout_s=0.3)) as c:
        c.status()
        held = _HeldQueue()
        stop_listening = c._listen_events(held)
        other = Event(t_s=0.0, kind=EventKind.COMMAND_REJECTED,
                      command=MessageType.RESET_ESTIMATES, command_seq=7)
        delivering = threading.Thread(target=c._on_event, args=(1, other), daemon=True)
        delivering.start()
        assert held.entered.wait(5.0)                 # an event is mid-delivery, and stays so
        answers: list = []
        t_call = time.monotonic()
        commanding = threading.Thread(target=lambda: answers.append(c.command(EmergencyStop())),
                                      daemon=True)
        commanding.start()
        deadline = time.monotonic() + 5.0
        while not any(isinstance(m, EmergencyStop) for m in daemon.commands) \
                and time.monotonic() < deadline:
            time.sleep(0.01)
        put_while_held = any(isinstance(m, EmergencyStop) for m in daemon.commands)
        still_held = delivering.is_alive()
        held.release.set()                             # the answer is delivered after it
        delivering.join(5.0)
        commanding.join(5.0)
        stop_listening()
        assert still_held
        assert put_while_held, "the EmergencyStop was not put while an event was being delivered"
        assert answers, "the EmergencyStop was not answered once the delivery went on"
        seq, event = answers[0]
        assert event.kind is EventKind.COMMAND_ACCEPTED and event.command_seq == seq
        assert t_call < c.put_monotonic_s < time.monotonic()

def test_no_put_no_put_time(daemon, endpoint):
    with DriveClient("x", ZenohOptions.resolve([endpoint], env={}, connect_timeout_s=0.3)) as c:
        c.status()
        assert c.put_monotonic_s is None
