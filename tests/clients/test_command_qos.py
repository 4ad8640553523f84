"""How the client publishes commands (``command_qos``): never dropped in its own queue, the
safety key first and unbatched. The zenoh default for a put drops it after 1 ms without room."""
import os
import threading
import time

import pytest
import zenoh
from netports import free_port
from zenoh_peer import peer_session

from arcdrive.clients.api.client import _COMMAND_KEYS, command_qos


def test_every_command_key_blocks_for_room_instead_of_dropping():
    assert len(_COMMAND_KEYS) >= 3 and "cmd_safety" in _COMMAND_KEYS
    for name in _COMMAND_KEYS:
        assert command_qos(name)["congestion_control"] == zenoh.CongestionControl.BLOCK, name
    assert command_qos("cmd_safety") == {"congestion_control": zenoh.CongestionControl.BLOCK,
                                         "priority": zenoh.Priority.REAL_TIME, "express": True}
    assert "priority" not in command_qos("cmd_trajectory")


def test_a_publisher_declared_so_reports_it():
    with peer_session() as session:                    # loopback only, no scouting
        pub = session.declare_publisher("arcdrive/x/cmd/safety", **command_qos("cmd_safety"))
        assert pub.congestion_control == zenoh.CongestionControl.BLOCK
        assert pub.priority == zenoh.Priority.REAL_TIME
        pub.undeclare()


def _starved_bursts(qos: dict) -> tuple[int, int]:
    """(sent, received): bursts of 5 safety puts for 1 s on CPU 0, where a SCHED_FIFO 50 thread
    takes 3 ms of every 10 ms from zenoh's own threads (the putter runs above it, at 60)."""
    ep = f"tcp/127.0.0.1:{free_port()}"
    done = threading.Event()
    sent = [0]

    def hog() -> None:
        os.sched_setaffinity(0, {0})
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(50))
        while not done.is_set():
            t = time.monotonic()
            while time.monotonic() - t < 0.003:
                pass
            time.sleep(0.007)

    def put_bursts(pub) -> None:
        os.sched_setaffinity(0, {0})
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(60))
        t0 = time.monotonic()
        while time.monotonic() - t0 < 1.0 and sent[0] < 20_000:
            for _ in range(5):
                pub.put(b"\x00" * 40)
                sent[0] += 1
            time.sleep(0.001)

    with peer_session(listen=[ep]) as hub, peer_session(connect=[ep]) as client:
        sub = hub.declare_subscriber("arcdrive/x/cmd/safety", zenoh.handlers.RingChannel(100_000))
        pub = client.declare_publisher("arcdrive/x/cmd/safety", **qos)
        deadline = time.monotonic() + 5.0
        while not pub.matching_status.matching and time.monotonic() < deadline:
            time.sleep(0.01)
        starve, putter = threading.Thread(target=hog), threading.Thread(target=put_bursts, args=(pub,))
        starve.start()
        putter.start()
        putter.join()
        done.set()
        starve.join()
        received, deadline = 0, time.monotonic() + 5.0
        while received < sent[0] and time.monotonic() < deadline:
            if sub.try_recv() is None:
                time.sleep(0.01)
            else:
                received += 1
        pub.undeclare()
    return sent[0], received


def test_quick_puts_are_all_delivered_while_the_sending_thread_of_zenoh_is_starved():
    """The shape of a loaded machine or a stalled CPU. Beside it, zenoh's default (drop) on the
    same bursts, measured, not held: it lost 27 of 2,990 and 298 of 1,780 in two runs here."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except PermissionError:
        pytest.skip("SCHED_FIFO is not permitted here")
    drop_sent, drop_received = _starved_bursts(
        {**command_qos("cmd_safety"), "congestion_control": zenoh.CongestionControl.DROP})
    sent, received = _starved_bursts(command_qos("cmd_safety"))
    print(f"\nstarved sender: zenoh's default lost {drop_sent - drop_received} of {drop_sent}; "
          f"command_qos lost {sent - received} of {sent}")
    assert sent > 1000 and received == sent
