"""The timed loop on a fake clock: absolute deadlines, skip-ahead after a pause, statistics."""
from __future__ import annotations

import threading

import pytest

from arcdrive.service.loop.clock import FakeClock
from arcdrive.service.loop.timing import Schedule, TimingStats
from arcdrive.twin import Stage

from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.runner import AxisSlot, ControlLoop

from loop_rig import config

T = 0.4e-3


class WorkingDrive(InProcessDrive):
    """The in-process drive on a real Stage, where every SYNC (command sent) costs ``work_s``
    of fake time, plus one injected pause; it records when each cycle sent its command."""

    def __init__(self, clock: FakeClock, work_s: float, pause_at: int | None = None,
                 pause_s: float = 0.0) -> None:
        super().__init__(Stage())
        self.clock, self.work_s = clock, work_s
        self.pause_at, self.pause_s, self.steps = pause_at, pause_s, 0
        self.start_times: list[float] = []

    def send(self, command) -> None:
        self.start_times.append(self.clock.now_s())
        self.clock.advance(self.work_s + (self.pause_s if self.steps == self.pause_at else 0.0))
        self.steps += 1
        super().send(command)


def run(drive_kw, cycles, t0=100.0, clock_mode="realtime", clock=None):
    clock = clock or FakeClock(t0)
    drive = WorkingDrive(clock, **drive_kw)
    cfg = config(clock_mode)
    loop = ControlLoop([AxisSlot(AxisCore(cfg.axes[0], T), drive)], cfg.loop, clock, None,
                       cfg.stream)
    report = loop.run(threading.Event(), max_cycles=cycles)
    return clock, drive, loop, report


def test_deadlines_are_absolute_multiples_of_the_period():
    clock, plant, loop, report = run({"work_s": 0.1e-3}, 20)
    # the loop slept to t0 + n T exactly (no drift from the work done in between)
    assert clock.sleeps[:20] == [100.0 + n * T for n in range(20)]
    assert plant.start_times[:20] == [100.0 + n * T + 0 for n in range(20)]
    assert report.overruns == 0 and report.skipped == 0
    assert report.period_mean_s == pytest.approx(T, rel=1e-9)


def test_a_2ms_pause_skips_ahead_without_a_burst():
    clock, plant, loop, report = run({"work_s": 0.1e-3, "pause_at": 10, "pause_s": 2e-3}, 40)
    starts = plant.start_times
    # cycle 10 started at 10 T and ended at 10.25 T + 2 ms = 15.25 T: deadlines 11..15 are skipped
    assert starts[10] == pytest.approx(100.0 + 10 * T)
    assert starts[11] == pytest.approx(100.0 + 16 * T)
    gaps = [b - a for a, b in zip(starts, starts[1:])]
    assert min(gaps) >= T - 1e-12, "two cycles inside one period: the loop burst to catch up"
    assert report.overruns == 1 and report.skipped == 5
    # still on the grid after the pause
    assert all(abs((s - 100.0) / T - round((s - 100.0) / T)) < 1e-6 for s in starts)
    # the plant's clock followed the grid through the skip: one sample per grid period, the
    # 5 skipped ones stepped at the SYNC after the pause (protocol.can.cyclic)
    grid = [round((s - 100.0) / T) for s in starts]
    # (+ 1: the sample after the last SYNC is stepped ahead, off the answer's path)
    assert plant.drive.samples == grid[-1] + 1 and grid[11] - grid[10] == 6


def test_statistics_of_late_wakeups():
    class LateClock(FakeClock):
        lateness = [0.0, 10e-6, 20e-6, 300e-6]   # a sequence of wake-up delays, cycled

        def sleep_until(self, t_s):
            super().sleep_until(t_s + self.lateness[len(self.sleeps) % 4])

    _, _, loop, report = run({"work_s": 0.05e-3}, 400, clock=LateClock(0.0))
    assert report.cycles >= 400          # + the safe-stop cycles
    assert report.jitter_p50_s == pytest.approx(10e-6, abs=1.5e-6)
    assert report.jitter_p99_s == pytest.approx(300e-6, abs=1.5e-6)
    assert report.jitter_max_s == pytest.approx(300e-6, rel=1e-6)
    assert report.overruns == 0
    stats = loop.stats.loop_stats()
    assert stats.cycles >= 400 and stats.jitter_s == pytest.approx(300e-6, rel=1e-3)


def test_schedule_counts_every_skipped_deadline():
    s = Schedule(1.0, 0.0)
    assert s.finish(0.5) == 0 and s.deadline_s == 1.0
    assert s.finish(1.0 + 0.2) == 0 and s.deadline_s == 2.0
    assert s.finish(5.5) == 3 and s.deadline_s == 6.0      # 3, 4, 5 skipped
    st = TimingStats(1.0)
    st.start(0.0, 0.0)
    st.end(4)
    assert st.report().overruns == 1 and st.report().skipped == 4


def test_lockstep_has_no_deadlines_and_runs_every_cycle():
    # each cycle takes 2.5 periods, and the plant still advances one T_s per command
    clock, drive, _, report = run({"work_s": 1e-3}, 50, clock_mode="lockstep")
    assert clock.sleeps == [] and report.overruns == 0
    assert drive.steps >= 50 and drive.drive.samples == drive.steps
