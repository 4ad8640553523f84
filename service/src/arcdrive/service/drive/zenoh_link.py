"""A drive (the twin node, or a drive gateway) over zenoh: DriveCommand published on the
protocol's drive/command key, DriveFeedback taken from drive/feedback. The session belongs to
the caller (one per process); this link only declares its publisher and subscriber.

Freshness: zenoh numbers each feedback message (header seq, +1 per message of the publisher).
A frame whose seq is not newer than the last one taken (a duplicate, or one overtaken by its
successor) is dropped and counted ``stale``: handed to the loop it would be an old position
presented as new, and the law's velocity difference would kick u to its limit (FAULTS.md).
Which SYNC a frame answers is its DriveFeedback seq; the axis core orders measurements by
it (``loop.axis``), so this header check is only the transport's own duplicate filter.

A restarted publisher (a new twin) numbers from 1 again: a seq more than ``RESTART_WINDOW``
behind is taken at once, and so is any frame that comes ``RESYNC_AFTER_S`` or more after the
last one taken (duplicates and overtaken frames trail their originals by a cycle or two; a
new twin starts after the old one has been silent for at least the watchdog's cycles).
"""
from __future__ import annotations

import time

import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import DriveCommand, DriveFeedback
from arcdrive.service.drive.base import DriveLink

RESTART_WINDOW = 1024     # header seqs: further behind than this is a new publisher
RESYNC_AFTER_S = 0.005    # 12.5 cycles of silence: whatever comes next starts a new stream
RING_FRAMES = 16          # feedback frames kept between two reads (the newest ones)
POLL_S = 20e-6            # how often a waiting receive looks again


def is_fresh(seq: int, last: int | None) -> bool:
    """``seq`` is newer than ``last`` (mod 2**32), or so far behind that the publisher restarted."""
    if last is None:
        return True
    ahead = (seq - last) & 0xFFFF_FFFF
    return 0 < ahead < (1 << 31) or (last - seq) & 0xFFFF_FFFF > RESTART_WINDOW


class ZenohDrive(DriveLink):
    name = "zenoh"

    def __init__(self, session: zenoh.Session, axis: str) -> None:
        self.malformed = self.stale = 0
        self._taken_at = 0.0
        self._seq = 0
        self._last_rx: int | None = None
        self._latest: DriveFeedback | None = None
        self._pub = session.declare_publisher(keys.key_drive_command(axis), express=True,
                                              priority=zenoh.Priority.REAL_TIME)
        # a channel, not a callback: zenoh's threads queue frames without taking the GIL, and
        # the loop thread decodes them when it reads (no GIL hand-over inside the cycle)
        self._sub = session.declare_subscriber(keys.key_drive_feedback(axis),
                                               zenoh.handlers.RingChannel(RING_FRAMES))
        self._closed = False
        self.foreign = 0                      # frames from a drive that does not hold the axis
        self._holder: bytes | None = None
        self._owned = False

    def accept_only(self, holder: bytes | None) -> None:
        """Take feedback only from the drive whose attachment is ``holder`` (None: from none).

        Called by the daemon's ownership watch (``daemon/ownership.py``); a new holder is a new
        stream, so its seqs start afresh whatever the old one's were."""
        if holder != self._holder:
            self._last_rx = self._latest = None
        self._holder, self._owned = holder, True

    @classmethod
    def from_axis(cls, axis, *, session=None, plant=None) -> "ZenohDrive":
        return cls(session, axis.name)

    def _on_feedback(self, sample: zenoh.Sample) -> None:
        if self._owned and (sample.attachment is None
                            or sample.attachment.to_bytes() != self._holder):
            self.foreign += 1
            return
        try:
            env = codec.decode(sample.payload.to_bytes())
        except DecodeError:
            self.malformed += 1
            return
        msg = env.message
        if type(msg) is not DriveFeedback:
            self.malformed += 1
            return
        now = time.monotonic()
        if not is_fresh(env.seq, self._last_rx) and now - self._taken_at < RESYNC_AFTER_S:
            self.stale += 1
            return
        self._taken_at = now
        self._last_rx = env.seq
        self._latest = msg

    def send(self, command: DriveCommand) -> None:
        self._seq = (self._seq + 1) & 0xFFFF_FFFF
        self._pub.put(codec.encode(command, self._seq))

    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None:
        end = time.monotonic() + timeout_s
        while True:
            while (sample := self._sub.try_recv()) is not None:
                self._on_feedback(sample)
            fb = self._latest
            if fb is not None and (seq is None or fb.seq == seq):
                self._latest = None
                return fb
            if time.monotonic() >= end:
                return None                  # an older frame stays for the next call
            time.sleep(POLL_S)

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            for entity in (self._sub, self._pub):
                try:
                    entity.undeclare()
                except zenoh.ZError:
                    pass
