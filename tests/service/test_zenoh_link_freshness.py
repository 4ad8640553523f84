"""The zenoh drive link's freshness rule: duplicates and overtaken frames are dropped, a
restarted twin (numbering from 1 again) is followed."""
from types import SimpleNamespace

from arcdrive.protocol import codec
from arcdrive.protocol.messages import DriveFeedback
from arcdrive.service.drive import zenoh_link
from arcdrive.service.drive.zenoh_link import RESYNC_AFTER_S, ZenohDrive


class _Session:
    """Only what the link declares; ``callback`` queues a frame where the link's channel
    (``try_recv``) takes it at the next receive."""

    def declare_publisher(self, *a, **k):
        return SimpleNamespace(put=lambda payload: None, undeclare=lambda: None)

    def declare_subscriber(self, key, handler):
        queue: list = []
        self.callback = queue.append
        return SimpleNamespace(undeclare=lambda: None,
                               try_recv=lambda: queue.pop(0) if queue else None)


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
