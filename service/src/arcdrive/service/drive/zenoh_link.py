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

Waiting: zenoh's thread hands each feedback sample to a bounded ring (the newest
``RING_FRAMES``) and sets an event; a waiting ``receive`` or ``wait_answer`` blocks on that
event, so an answer is taken the moment it arrives and a waiting loop uses no CPU. Decoding
happens in the loop's thread, when it reads. Each sample is stamped when zenoh hands it over,
and ``answer_latency`` times each answer from its command's send (``drive.latency``).
"""
from __future__ import annotations

import threading
import time
from collections import deque

import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol.can.horizon import HorizonFrame
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import DriveCommand, DriveFeedback, DriveHorizonFeedback
from arcdrive.service.drive.base import DriveLink
from arcdrive.service.drive.latency import AnswerLatency

RESTART_WINDOW = 1024     # header seqs: further behind than this is a new publisher
RESYNC_AFTER_S = 0.005    # 12.5 cycles of silence: whatever comes next starts a new stream
RING_FRAMES = 16          # feedback frames kept between two reads (the newest ones)
SENT_KEPT = 64            # send times kept, by DriveCommand.seq, to time the answers


def is_fresh(seq: int, last: int | None) -> bool:
    """``seq`` is newer than ``last`` (mod 2**32), or so far behind that the publisher restarted."""
    if last is None:
        return True
    ahead = (seq - last) & 0xFFFF_FFFF
    return 0 < ahead < (1 << 31) or (last - seq) & 0xFFFF_FFFF > RESTART_WINDOW


class ZenohDrive(DriveLink):
    name = "zenoh"
    horizon = True

    def __init__(self, session: zenoh.Session, axis: str) -> None:
        self.malformed = self.stale = 0
        self._taken_at = 0.0
        self._seq = 0
        self._last_rx: int | None = None
        self._latest: DriveFeedback | None = None
        self._pub = session.declare_publisher(keys.key_drive_command(axis), express=True,
                                              priority=zenoh.Priority.REAL_TIME)
        # the callback only queues the sample and wakes the reader (a few µs of zenoh's thread);
        # the loop thread decodes when it reads, off zenoh's path
        self._ring: deque = deque(maxlen=RING_FRAMES)     # (arrival time, sample)
        self._sent_at: list[tuple[int, float]] = [(-1, 0.0)] * SENT_KEPT
        self.answer_latency = AnswerLatency()
        self._arrived = threading.Event()
        self._sub = session.declare_subscriber(keys.key_drive_feedback(axis), self._on_sample)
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

    def _on_sample(self, sample: zenoh.Sample) -> None:
        """zenoh's thread: stamp, queue, wake the reader, nothing more."""
        self._ring.append((time.monotonic(), sample))
        self._arrived.set()

    def _drain(self) -> None:
        while True:
            try:
                arrived_s, sample = self._ring.popleft()
            except IndexError:
                return
            self._on_feedback(sample, arrived_s)

    def _on_feedback(self, sample: zenoh.Sample, arrived_s: float) -> None:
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
        if type(msg) is not DriveFeedback and type(msg) is not DriveHorizonFeedback:
            self.malformed += 1
            return
        now = time.monotonic()
        if not is_fresh(env.seq, self._last_rx) and now - self._taken_at < RESYNC_AFTER_S:
            self.stale += 1
            return
        self._taken_at = now
        self._last_rx = env.seq
        self._latest = msg
        seq, sent_s = self._sent_at[msg.seq % SENT_KEPT]
        if seq == msg.seq:
            self.answer_latency.add(arrived_s - sent_s)

    def send(self, command: DriveCommand | HorizonFrame) -> None:
        self._seq = (self._seq + 1) & 0xFFFF_FFFF
        self._sent_at[command.seq % SENT_KEPT] = (command.seq, time.monotonic())
        payload = (codec.encode_frame(command, self._seq) if type(command) is HorizonFrame
                   else codec.encode(command, self._seq))
        self._pub.put(payload)

    def _wait(self, timeout_s: float, seq: int | None) -> bool:
        """Block until the newest fresh frame answers ``seq`` (any frame: None), or timeout."""
        end = time.monotonic() + timeout_s
        while True:
            self._arrived.clear()             # before draining: a frame after it sets it again
            self._drain()
            fb = self._latest
            if fb is not None and (seq is None or fb.seq == seq):
                return True
            left = end - time.monotonic()
            if left <= 0.0:
                return False
            self._arrived.wait(left)

    def wait_answer(self, seq: int, timeout_s: float) -> bool:
        return self._wait(timeout_s, seq)

    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None:
        if not self._wait(timeout_s, seq):
            return None                      # an older frame stays for the next call
        fb, self._latest = self._latest, None
        return fb

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            for entity in (self._sub, self._pub):
                try:
                    entity.undeclare()
                except zenoh.ZError:
                    pass
