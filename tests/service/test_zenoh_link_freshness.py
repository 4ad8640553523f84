"""The zenoh drive link's freshness rule: duplicates and overtaken frames are dropped, a
restarted twin (numbering from 1 again) is followed."""
import threading
import time
from types import SimpleNamespace

import pytest

from arcdrive.protocol import codec
from arcdrive.protocol.messages import DriveFeedback
from arcdrive.service.drive import zenoh_link
from arcdrive.service.drive.zenoh_link import RESYNC_AFTER_S, ZenohDrive


class _Session:
    """Only what the link declares; ``callback`` is the link's subscriber callback, which zenoh
    calls from its own thread for each frame."""

    def declare_publisher(self, *a, **k):
        return SimpleNamespace(put=lambda payload: None, undeclare=lambda: None)

    def declare_subscriber(self, key, handler):
        self.callback = handler
        return SimpleNamespace(undeclare=lambda: None)


def _frame(header_seq: int, counts: int) -> SimpleNamespace:
    data = codec.encode(DriveFeedback(seq=1, statusword=0x0237, position_counts=counts), header_seq)
    return SimpleNamespace(payload=SimpleNamespace(to_bytes=lambda: data))


def test_duplicates_dropped_and_a_restarted_twin_followed(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(zenoh_link.time, "monotonic", lambda: now[0])
    session = _Session()
    link = ZenohDrive(session, "x")
    feed = session.callback
    feed(_frame(500, 10))
    assert link.receive(0.0).position_counts == 10
    now[0] += 0.0004
    feed(_frame(500, 11))                     # a duplicate one cycle later: dropped
    feed(_frame(499, 12))                     # overtaken: dropped
    assert link.receive(0.0) is None and link.stale == 2
    now[0] += RESYNC_AFTER_S                  # the old twin has gone quiet; a new one starts at 1
    feed(_frame(1, 20))
    assert link.receive(0.0).position_counts == 20
    now[0] += 0.0004
    feed(_frame(2, 21))
    assert link.receive(0.0).position_counts == 21
    link.close()


def test_quiet_gap_shorter_than_the_resync_time_still_drops_old_frames(monkeypatch):
    now = [5.0]
    monkeypatch.setattr(zenoh_link.time, "monotonic", lambda: now[0])
    session = _Session()
    link = ZenohDrive(session, "x")
    session.callback(_frame(40, 1))
    link.receive(0.0)
    now[0] += RESYNC_AFTER_S / 2
    session.callback(_frame(39, 2))
    assert link.receive(0.0) is None and link.stale == 1
    session.callback(_frame(41, 3))          # and the link is alive: the next newer frame is taken
    assert link.receive(0.0).position_counts == 3
    link.close()


def _answer(header_seq: int, sync: int) -> SimpleNamespace:
    data = codec.encode(DriveFeedback(seq=sync, statusword=0x0237, position_counts=sync), header_seq)
    return SimpleNamespace(payload=SimpleNamespace(to_bytes=lambda: data), attachment=None)


def test_a_waiting_receive_wakes_on_the_answer_and_never_polls(monkeypatch):
    def no_sleep(_s):
        raise AssertionError("the link slept to poll: a waiting receive must block on the arrival")
    monkeypatch.setattr(zenoh_link.time, "sleep", no_sleep)
    session = _Session()
    link = ZenohDrive(session, "x")
    session.callback(_answer(1, 6))
    delivered = threading.Event()

    def deliver():                            # zenoh's thread, later: the answer to SYNC 7
        session.callback(_answer(2, 7))
        delivered.set()
    threading.Timer(0.05, deliver).start()
    t = time.monotonic()
    assert link.wait_answer(7, 5.0)           # the answer to 6 is in, but not the one waited for
    took = time.monotonic() - t
    assert delivered.is_set() and took < 2.0
    fb = link.receive(0.0)                    # the wait took no frame: the cycle takes it
    assert fb.seq == 7 and link.receive(0.0) is None
    t = time.monotonic()
    assert not link.wait_answer(8, 0.02)      # nothing comes: False after the timeout
    assert time.monotonic() - t >= 0.02
    link.close()


def test_each_answer_is_timed_from_its_commands_send(monkeypatch):
    from arcdrive.protocol.messages import DriveCommand
    now = [50.0]
    monkeypatch.setattr(zenoh_link.time, "monotonic", lambda: now[0])
    session = _Session()
    link = ZenohDrive(session, "x")
    for seq, took_s in ((7, 155e-6), (8, 650e-6)):
        link.send(DriveCommand(seq=seq, controlword=0, u_v=0.0))
        now[0] += took_s
        session.callback(_answer(seq, seq))
        assert link.receive(0.0).seq == seq
    session.callback(_answer(9, 9))              # an answer to no command sent: not timed
    link.receive(0.0)
    lat = link.answer_latency
    assert lat.count == 2 and lat.max_s == pytest.approx(650e-6)
    assert lat.percentile_s(0.5) == pytest.approx(160e-6)     # the upper edge of 155 µs's bin
    assert lat.later_than(0.4e-3) == 0.5
    link.close()
