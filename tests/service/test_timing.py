"""The timed loop on a fake clock: absolute deadlines, skip-ahead after a pause, statistics."""
from __future__ import annotations

import threading

import pytest

from arcdrive.service.loop.clock import FakeClock
from arcdrive.service.loop.timing import Schedule, TimingStats
from arcdrive.twin import Stage

from loop_rig import config, inprocess_loop

T = 0.4e-3


class WorkingPlant:
    """A real Stage whose every step costs ``work_s`` of fake time, plus one injected pause."""

    def __init__(self, clock: FakeClock, work_s: float, pause_at: int | None = None,
                 pause_s: float = 0.0) -> None:
        self.stage, self.clock, self.work_s = Stage(), clock, work_s
        self.pause_at, self.pause_s, self.steps = pause_at, pause_s, 0
        self.start_times: list[float] = []

    def step(self, u_V: float) -> float:
        self.start_times.append(self.clock.now_s())
        self.clock.advance(self.work_s + (self.pause_s if self.steps == self.pause_at else 0.0))
        self.steps += 1
        return self.stage.step(u_V)


def run(plant_kw, cycles, t0=100.0):
    clock = FakeClock(t0)
    plant = WorkingPlant(clock, **plant_kw)
    loop, _ = inprocess_loop(config("realtime"), plant, clock)
    report = loop.run(threading.Event(), max_cycles=cycles)
    return clock, plant, loop, report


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


def test_statistics_of_late_wakeups():
    clock = FakeClock(0.0)

    class LateClock(FakeClock):
        lateness = [0.0, 10e-6, 20e-6, 300e-6]   # a sequence of wake-up delays, cycled

        def sleep_until(self, t_s):
            super().sleep_until(t_s + self.lateness[len(self.sleeps) % 4])

    clock = LateClock(0.0)
    plant = WorkingPlant(clock, work_s=0.05e-3)
    loop, _ = inprocess_loop(config("realtime"), plant, clock)
    report = loop.run(threading.Event(), max_cycles=400)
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
    clock = FakeClock(0.0)
    plant = WorkingPlant(clock, work_s=1e-3)       # each cycle takes 2.5 periods
    loop, _ = inprocess_loop(config("lockstep"), plant, clock)
    report = loop.run(threading.Event(), max_cycles=50)
    assert clock.sleeps == [] and report.overruns == 0
    assert plant.steps >= 50
