"""The real-time loop sends every command at its deadline, whatever answer has arrived, and a
late answer is one missed row: in Status ``missed_feedback`` and as the row's FEEDBACK_STALE,
the same count. On a fake clock, with answers whose arrival times the test sets."""
from __future__ import annotations

import threading

import pytest

from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.clock import FakeClock
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.streaming.outbox import Outbox
from arcdrive.twin import Stage

from loop_rig import config, drain

T = 0.4e-3
T0 = 100.0
LATENCY_S = 0.25 * T           # a normal answer: in well before the next deadline


class LatencyDrive(InProcessDrive):
    """The in-process drive whose answer to command k arrives ``late.get(k, LATENCY_S)`` after
    it was sent, on the fake clock. A blocked wait advances the fake clock as a blocked thread
    would see it pass: to the arrival, or by the whole timeout."""

    def __init__(self, clock: FakeClock, late: dict[int, float]) -> None:
        super().__init__(Stage())
        self.clock, self.late = clock, late
        self.sent_at: list[float] = []
        self.in_flight: list[tuple[float, object]] = []      # (arrival time, feedback), sent order

    def send(self, command) -> None:
        k = len(self.sent_at)
        self.sent_at.append(self.clock.now_s())
        super().send(command)
        fb = super().receive(0.0)
        self.in_flight.append((self.clock.now_s() + self.late.get(k, LATENCY_S), fb))

    def _block(self, timeout_s: float, seq: int | None) -> bool:
        now = self.clock.now_s()
        times = [t for t, fb in self.in_flight if seq is None or fb.seq == seq]
        if times and min(times) <= now + timeout_s:
            self.clock.advance(max(min(times) - now, 0.0))
            return True
        self.clock.advance(max(timeout_s, 0.0))
        return False

    def wait_answer(self, seq: int, timeout_s: float) -> bool:
        return self._block(timeout_s, seq)

    def receive(self, timeout_s: float, seq: int | None = None):
        if timeout_s > 0.0:
            self._block(timeout_s, seq)
        now = self.clock.now_s()
        arrived = [x for x in self.in_flight if x[0] <= now]
        if seq is not None:
            arrived = [x for x in arrived if x[1].seq == seq]
        if not arrived:
            return None
        newest = arrived[-1]                  # the link keeps the newest frame (header seq)
        self.in_flight = [x for x in self.in_flight if self.in_flight.index(x) >
                          self.in_flight.index(newest)]
        return newest[1]


def _run(late: dict[int, float], cycles: int = 60):
    clock = FakeClock(T0)
    drive = LatencyDrive(clock, late)
    cfg = config("realtime", loop={"split": False})     # the plain exchange: u every cycle
    outbox = Outbox(100_000)
    loop = ControlLoop([AxisSlot(AxisCore(cfg.axes[0], T), drive)], cfg.loop, clock, outbox,
                       cfg.stream)
    report = loop.run(threading.Event(), max_cycles=cycles)
    rows = [s for i in drain(outbox) if i.kind == "telemetry" for s in i.message.samples]
    return drive, loop, report, rows


def test_every_command_leaves_at_its_deadline_whatever_answer_came_late():
    # the answers to SYNC 20 and 21 arrive 1.5 periods after they were sent
    drive, loop, report, rows = _run({20: 1.5 * T, 21: 1.5 * T})
    assert report.overruns == 0
    assert drive.sent_at == pytest.approx([T0 + n * T for n in range(len(drive.sent_at))],
                                          abs=1e-12, rel=0)


def test_a_late_answer_is_one_missed_row_and_the_next_answer_is_on_time():
    drive, loop, report, rows = _run({20: 1.5 * T, 21: 1.5 * T})
    stale = [r.cycle for r in rows if r.flags & F.FEEDBACK_STALE]
    # row 20: nothing new at deadline 21; row 21: at deadline 22 only the answer to 20 is in
    # (fresh, but not the position at 21); row 22 is whole again: no cascade
    assert stale == [20, 21]
    assert loop.stats.missed_feedback == len(stale)
    assert loop.status(loop.axes[0].core).stats.missed_feedback == 2


def test_answers_on_time_are_never_missed():
    drive, loop, report, rows = _run({})
    assert len(rows) >= 58
    assert not [r.cycle for r in rows if r.flags & F.FEEDBACK_STALE]
    assert loop.stats.missed_feedback == 0


class CountingDrive(LatencyDrive):
    def __init__(self, clock: FakeClock) -> None:
        super().__init__(clock, {})
        self.waits = 0

    def wait_answer(self, seq: int, timeout_s: float) -> bool:
        self.waits += 1
        return super().wait_answer(seq, timeout_s)


@pytest.mark.parametrize("split", [False, True])
def test_only_the_plain_exchange_wakes_for_an_answer_before_its_deadline(split):
    """Split, the drive's samples wait for the next deadline without loss (they come back in
    order, once each): the loop sleeps to the deadline and takes what came, one wake-up per
    exchange instead of two. Plain, u needs this SYNC's position: the loop waits for it."""
    from arcdrive.protocol import messages as m

    clock = FakeClock(T0)
    drive = CountingDrive(clock)
    cfg = config("realtime", loop={"split": split, "split_every": 8})
    slot = AxisSlot(AxisCore(cfg.axes[0], T), drive)
    loop = ControlLoop([slot], cfg.loop, clock, Outbox(100_000), cfg.stream)
    slot.inbox.put((m.Enable(), 1))
    loop.run(threading.Event(), max_cycles=400)
    core = slot.core
    assert core.exchange_split is split and core.faults == 0
    exchanges = len(drive.sent_at)
    if split:
        assert drive.waits <= 1 and core.lost_samples == 0     # the first cycle is plain
        assert 400 / 8 <= exchanges < 400 / 8 + 10
    else:
        assert exchanges >= 400 and drive.waits >= exchanges - 4   # all but the stop's last
