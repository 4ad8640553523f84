"""The timed loop on a fake clock: absolute deadlines, skip-ahead after a pause, statistics."""
from __future__ import annotations

import threading

import pytest

from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import SampleFlags
from arcdrive.service.config import load_config
from arcdrive.service.loop.clock import FakeClock
from arcdrive.service.loop.timing import Schedule, TimingStats
from arcdrive.twin import Stage

from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.streaming.outbox import Item, Outbox
from arcdrive.service.streaming.recorder import Recorder

from loop_rig import config, drain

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


def run(drive_kw, cycles, t0=100.0, clock_mode="realtime", clock=None, outbox=None):
    clock = clock or FakeClock(t0)
    drive = WorkingDrive(clock, **drive_kw)
    cfg = config(clock_mode, loop={"split": False})     # the plain exchange: u every cycle
    loop = ControlLoop([AxisSlot(AxisCore(cfg.axes[0], T), drive)], cfg.loop, clock, outbox,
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

        def sleep_until(self, t_s, exact=True):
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


def _recorded(pause_at: int, pause_s: float, tmp_path, cycles: int = 160):
    """A real-time run on the fake clock with one pause, its telemetry through the daemon's
    recorder; returns (the samples in order, the recorder)."""
    outbox = Outbox(100_000)
    run({"work_s": 0.1e-3, "pause_at": pause_at, "pause_s": pause_s}, cycles, outbox=outbox)
    rec = Recorder("x", tmp_path / f"rec-{pause_at}.csv")
    telemetry = [i for i in drain(outbox) if i.kind == "telemetry"]
    for seq, item in enumerate(telemetry):
        rec.deliver(item, b"", seq)
    rec.close()
    return [s for i in telemetry for s in i.message.samples], rec


@pytest.mark.parametrize("pause_s", [2e-3, 30e-3])     # 5 and 75 deadlines: below and above N
def test_a_pause_in_any_cycle_flags_its_own_sample_and_the_recorder_sees_no_lost_data(
        pause_s, tmp_path):
    """The cycle that overran carries OVERRUN in its own sample, also when that sample
    completed a telemetry batch (N = 50): the skip is known only at the cycle's end, so the
    batch leaves after it. The recorder then counts the jump as skipped deadlines, not lost
    data. (Otherwise a 75-deadline skip in a batch's last cycle, a 30 ms stall of the host, is
    counted as a recording gap, as in a soak.)"""
    skipped = round(pause_s / T)
    for pause_at in range(40, 100):      # every position in a batch, its last one included
        out, rec = _recorded(pause_at, pause_s, tmp_path)
        jumps = [(a, b) for a, b in zip(out, out[1:]) if b.cycle != a.cycle + 1]
        assert len(jumps) == 1, (pause_at, [(a.cycle, b.cycle) for a, b in jumps])
        a, b = jumps[0]
        assert b.cycle - a.cycle - 1 == skipped, pause_at
        assert a.flags & SampleFlags.OVERRUN, f"pause in step {pause_at}: sample {a.cycle} unflagged"
        assert [s.cycle for s in out if s.flags & SampleFlags.OVERRUN] == [a.cycle]
        assert (rec.gap_count, rec.gap_samples) == (0, 0), pause_at
        assert rec.rows == len(out)


def test_the_recorder_counts_a_lost_batch_and_an_unflagged_jump_as_lost_data(tmp_path):
    """The other side of the check above: without OVERRUN, a jump in ``cycle`` is lost data,
    a whole batch (50) or a few cycles at a batch boundary alike."""
    def batch(first: int):
        return Item("telemetry", "x", m.Telemetry(tuple(
            m.TelemetrySample(c, c * T, 0.0, 0.0, 0.0, 0.0, 0.0) for c in range(first, first + 50))))
    rec = Recorder("x", tmp_path / "lost.csv")
    for seq, first in enumerate((0, 50, 150, 203)):      # 100..149 lost, then 200..202 unflagged
        rec.deliver(batch(first), b"", seq)
    rec.close()
    assert (rec.gap_count, rec.gap_samples, rec.rows) == (2, 53, 200)


def test_the_split_exchange_cycles_every_split_every_periods_and_keeps_every_row():
    """Once the axis runs the split exchange, a cycle comes every 2nd period (here
    split_every = 2; 8 is shipped), on the grid, without the spin; every SYNC still has its row, and the
    status and estimates streams keep their rates."""
    clock = FakeClock(100.0)
    drive = WorkingDrive(clock, 50e-6)
    cfg = config("realtime", loop={"split_every": 2})
    outbox = Outbox(100_000)
    loop = ControlLoop([AxisSlot(AxisCore(cfg.axes[0], T), drive)], cfg.loop, clock, outbox,
                       cfg.stream)
    slot = loop.axes[0]
    slot.inbox.put((m.Enable(), 1))
    slot.inbox.put((m.Sinusoid(0.01, 4.0, 0.0, 1.0), 2))
    loop.run(threading.Event(), max_cycles=1_500)
    grid = [round((s - 100.0) / T) for s in drive.start_times]
    split_from = next(i for i, k in enumerate(grid) if k + 2 == grid[i + 1])
    assert split_from < 5                                   # once the drive has answered
    assert all(b - a == 2 for a, b in zip(grid[split_from:], grid[split_from + 1:]))
    assert grid[-1] <= drive.drive.samples <= grid[-1] + 2   # the plant ran every SYNC
    assert len(grid) < 0.51 * grid[-1] + 10                 # in half the cycles
    items = list(drain(outbox))
    rows = [s.cycle for i in items if i.kind == "telemetry" for s in i.message.samples]
    assert rows == list(range(rows[0], rows[0] + len(rows))) and rows[-1] >= grid[-1] - 2
    span_s = grid[-1] * T
    status = sum(i.kind == "status" for i in items)
    estimates = sum(i.kind == "estimates" for i in items)
    assert abs(status - span_s * cfg.stream.status_rate_hz) <= 1
    assert abs(estimates - span_s * cfg.stream.estimates_rate_hz) <= 2
    assert not loop.axes[0].core.faults


@pytest.mark.parametrize("n", [50, 250])
def test_a_split_exchange_still_sends_telemetry_batch_samples_per_message(n):
    """Each split cycle brings split_every rows at once; a Telemetry message still carries
    exactly ``telemetry_batch`` of them (the last, flushed at the stop, fewer), so 50 is not
    rounded up to 56, nor the protocol's largest, 250, to an N it cannot encode."""
    clock = FakeClock(100.0)
    drive = WorkingDrive(clock, 50e-6)
    cfg = load_config({"loop": {"clock": "realtime", "split_every": 8},
                       "stream": {"telemetry_batch": n, "queue_size": 100_000}, "axes": {"x": {}}})
    outbox = Outbox(100_000)
    loop = ControlLoop([AxisSlot(AxisCore(cfg.axes[0], T), drive)], cfg.loop, clock, outbox,
                       cfg.stream)
    loop.axes[0].inbox.put((m.Enable(), 1))
    loop.axes[0].inbox.put((m.Sinusoid(0.01, 4.0, 0.0, 1.0), 2))
    loop.run(threading.Event(), max_cycles=3_000)          # periods of the grid
    assert loop.axes[0].core.exchange_split
    telemetry = [i.message for i in drain(outbox) if i.kind == "telemetry"]
    sizes = [len(t.samples) for t in telemetry]
    assert sum(sizes) >= 3_000
    assert set(sizes[:-1]) == {n} and 1 <= sizes[-1] <= n
    for t in telemetry:
        codec.encode(t, 0)                  # EncodeError beyond the protocol's N
