"""The split exchange end to end, sans-IO: AxisCore (the master) and the protocol's drive
emulation around the twin's Stage, cycle by cycle on the real-time (synchronous) grid, with
the master's own silences made by skipping grid indices, as a stalled daemon skips deadlines.
"""
from __future__ import annotations

import math
import re

import pytest

from arcdrive.clients.api.completion import CompletionTracker
from arcdrive.protocol import messages as m
from arcdrive.protocol.can.horizon import HorizonFrame
from arcdrive.protocol.enums import DriveState, Fault, SampleFlags
from arcdrive.service.config import load_config
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.twin import Stage

T = 0.4e-3
SINE = m.Sinusoid(amplitude_m=0.01, omega_rad_s=4 * math.pi, offset_m=0.0, duration_s=4.0)


class Rig:
    def __init__(self, split: bool, axis: dict | None = None, every: int = 1) -> None:
        cfg = load_config({"loop": {"clock": "realtime", "period_s": T},
                           "axes": {"x": axis or {}}})
        self.core = AxisCore(cfg.axes[0], T, lockstep=False)
        self.core.split_ok, self.core.split_every = split, every
        self.cycles = 0
        self.link = InProcessDrive(Stage())
        self.n, self.rows, self.sent = 0, [], []

    def cycle(self, commands=()) -> None:
        cmd = self.core.cycle(self.n, self.link.receive(0.0), list(commands))
        self.link.send(cmd)
        self.sent.append(type(cmd))
        self.rows += self.core.split_rows
        self.core.split_rows.clear()
        if self.core.last_sample is not None:
            self.rows.append(self.core.last_sample)
        self.cycles += 1
        self.n += self.core.split_every if self.core.exchange_split else 1   # as the runner steps

    def run_sine(self, until: int, silences: dict[int, int] | None = None) -> None:
        for _ in range(5):
            self.cycle()
        self.cycle([(m.Enable(), 1)])
        for _ in range(20):
            self.cycle()
        self.cycle([(SINE, 2)])
        while self.n < until:
            due = [n for n in (silences or {}) if self.n <= n < self.n + self.core.split_every]
            if due:
                self.n += silences.pop(due[0])    # the master ran no cycle: the grid went on
            self.cycle()

    def faults(self) -> list[str]:
        return [e.text for e in self.core.events if e.kind.name == "FAULT_RAISED"]

    def l2_um(self) -> float:
        e = [r.e_m for r in self.rows if 1.0 < r.t_s < 4.0]
        return 1e6 * math.sqrt(sum(x * x for x in e) / len(e))


def test_the_split_loop_tracks_as_well_as_the_plain_one_and_sends_horizons():
    plain, split = Rig(False), Rig(True)
    plain.run_sine(11_000)
    split.run_sine(11_000)
    assert HorizonFrame in split.sent and HorizonFrame not in plain.sent
    assert not plain.faults() and not split.faults()
    # the drive closes u_s on its own position at the SYNC: no cycle of computation delay
    assert split.l2_um() <= plain.l2_um()
    assert split.l2_um() < 1.0
    # every SYNC has its row, measured, once, in order
    cycles = [r.cycle for r in split.rows]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert not any(r.flags & SampleFlags.FEEDBACK_STALE for r in split.rows[10:])


@pytest.mark.parametrize("every", [2, 5, 8, 10])
def test_an_exchange_every_few_periods_tracks_as_one_every_period_and_keeps_every_row(every):
    """The shipped exchange comes every 8th period: the master cycles every ``every`` periods,
    the drive runs the SYNCs between on its own position from its horizon and answers them
    all. θ̂ reaches the master up to 2 ``every`` periods after its sample, and the drive moves
    u_a on for the samples it lacks (``HorizonLaw._unseen``): L2[e] within 1 % of one
    exchange every period (seen 0.99, 0.99, 0.98 and 0.98; without the drive's part, at 2, 5
    and 10: 1.02, 1.07, 1.20)."""
    l2_ratio_max = 1.01
    one, few = Rig(True), Rig(True, every=every)
    one.run_sine(11_000)
    few.run_sine(11_000)
    assert not few.faults(), few.faults()
    assert few.cycles < 1.1 * one.cycles / every            # the plain start aside
    assert few.core.lost_samples == 0
    cycles = [r.cycle for r in few.rows]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert cycles[-1] >= 11_000 - 2 * every
    assert not any(r.flags & SampleFlags.FEEDBACK_STALE for r in few.rows[10:])
    assert few.l2_um() <= l2_ratio_max * one.l2_um(), (few.l2_um(), one.l2_um())
    assert max(abs(r.e_m) for r in few.rows if r.t_s > 1.0) < 10e-6


def test_ten_ms_silences_of_the_master_change_nothing_and_lose_no_sample():
    quiet, stalled = Rig(True), Rig(True)
    quiet.run_sine(11_000)
    stalled.run_sine(11_000, {5_000 + 1_500 * k: 25 for k in range(6)})
    assert not stalled.faults(), stalled.faults()
    assert stalled.core.lost_samples == 0
    cycles = [r.cycle for r in stalled.rows]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert stalled.l2_um() < 1.1 * quiet.l2_um()
    assert max(abs(r.e_m) for r in stalled.rows) < 10e-6


@pytest.mark.parametrize("silent_ms", [20, 50, 80, 90])
def test_a_silence_the_horizon_covers_is_ridden_through(silent_ms):
    """The drive holds at least 234 SYNCs (94 ms) ahead: a daemon silent for less tracks on,
    the 71 ms of a daemon crowded by two axes, two twins and a flood on two cores included."""
    rig = Rig(True)
    rig.run_sine(8_000, {6_000: round(silent_ms * 1e-3 / T)})
    assert not rig.faults(), rig.faults()
    assert rig.core.lost_samples == 0
    assert max(abs(r.e_m) for r in rig.rows if r.cycle > 100) < 10e-6


@pytest.mark.parametrize("silent_ms", [110, 150])
def test_a_silence_beyond_the_horizon_stops_the_axis_by_name(silent_ms):
    rig = Rig(True)
    rig.run_sine(8_000, {6_000: round(silent_ms * 1e-3 / T)})
    assert rig.core.faults == Fault.COMMAND_HORIZON_EXHAUSTED, rig.faults()


def test_a_drive_holding_only_short_commands_is_counted_and_its_stop_names_what_it_held():
    """Only the short commands reach the drive (the full horizons lost on the way): it holds
    the SYNCs up to the next exchange and 8 more, not 94 ms, and every such answer is counted
    (``held_low``, the CONFIG reply's ``count.split_held_low``); then a 10 ms silence, which a
    full horizon covers, runs it out, and the fault names what its last answers held."""
    rig = Rig(True, every=2)
    rig.run_sine(6_000)
    assert rig.core.held_low == 0
    send = rig.link.send
    rig.link.send = lambda cmd: None if len(getattr(cmd, "flat", ())) > 5 * 20 else send(cmd)
    for _ in range(200):
        rig.cycle()
    assert rig.core.held_low > 100 and not rig.faults()   # from 250 held down to 125: 63
    rig.n += 25                            # 10 ms without a cycle
    for _ in range(50):
        rig.cycle()
    text = next(t for t in rig.faults() if "had no horizon" in t)
    assert re.search(r"SYNCs held@SYNC by its last answers: (\d+@\d+ ){4}\d+@\d+; last "
                     r"command: SYNC \d+", text), text
    assert all(int(h) < 20 for h in re.findall(r"(\d+)@", text)), text


def test_a_300_ms_silence_ends_in_the_drives_own_stop_with_its_named_fault():
    rig = Rig(True)
    rig.run_sine(8_000, {6_000: 750})
    assert rig.core.faults == Fault.COMMAND_HORIZON_EXHAUSTED, rig.faults()
    assert "horizon" in rig.faults()[0]
    assert rig.link.drive.state is DriveState.FAULT
    lo, hi = rig.core.stroke.min_m, rig.core.stroke.max_m
    stop = [r for r in rig.rows if 6_000 <= r.cycle < 6_750]
    assert stop and all(lo < r.y_m < hi for r in stop)
    assert abs(stop[-1].y_m - stop[-2].y_m) <= 1e-6        # at rest when it gave up
    # the drive's own stop is the fault's, not the trajectory's end: a client waiting for the
    # sinusoid (CompletionTracker) hears a fault, not a completed move
    own = [r for r in stop if not r.flags & SampleFlags.TRAJECTORY_ACTIVE]
    assert own and all(r.flags & SampleFlags.FAULT for r in own)
    tracker = CompletionTracker(SINE)
    for r in rig.rows:
        if r.cycle > 26 and tracker.feed(r):
            break
    assert tracker.faulted and tracker.report().samples > 5_000
    # the clear, a new enable and a move work again
    rig.cycle([(m.ClearFault(), 3)])
    for _ in range(60):
        rig.cycle()
    rig.cycle([(m.Enable(), 4)])
    for _ in range(20):
        rig.cycle()
    rig.cycle([(m.Move(rig.core.y_m + 0.002, 0.05, 1.0), 5)])
    for _ in range(1_500):
        rig.cycle()
    assert rig.core.faults == Fault.NONE and rig.core.state is DriveState.OPERATION_ENABLED
    assert abs(rig.rows[-1].e_m) < 10e-6


def test_a_drive_whose_master_fell_silent_runs_on_by_itself_and_stops_with_the_fault():
    """The node's watchdog (``CyclicDrive.run_on``): 10 ms of silence run 25 samples of the
    horizon, sample by sample; a master gone for good ends in the drive's own stop."""
    rig = Rig(True)
    rig.run_sine(6_000)
    drive = rig.link.drive
    grid, y0 = drive.grid, drive.position_counts
    assert drive.run_on(0.010) == 25 and drive.grid == grid + 25
    assert drive.state is DriveState.OPERATION_ENABLED and not drive.drive_faults
    assert drive.run_on(0.010) == 0                    # what is due ran already
    assert drive.position_counts != y0                 # the sine went on: not one u held
    assert drive.run_on(0.5) > 0
    assert drive.drive_faults == Fault.COMMAND_HORIZON_EXHAUSTED
    assert drive.state is DriveState.FAULT
    samples = drive.ring.pending(256)
    assert [s.sync for s in samples] == list(range(samples[0].sync, samples[-1].sync + 1))
    # the master comes back, its grid 0.51 s on: it gets the samples it lacks, and the fault
    rig.n += round(0.510 / T)
    for _ in range(5):
        rig.cycle()
    assert rig.core.faults == Fault.COMMAND_HORIZON_EXHAUSTED
    got = [r.cycle for r in rig.rows if r.cycle >= samples[0].sync]
    assert got[:len(samples)] == [s.sync for s in samples]


def test_a_new_master_takes_over_a_drive_that_holds_the_old_ones_horizon():
    """The daemon restarts (a new AxisCore, its grid from 0) while the drive is enabled and
    holds the old daemon's horizon: the drive runs it out by itself (the old one is silent),
    stops with its fault; the new master hears the fault, clears it, and the axis moves
    again, its samples and rows starting afresh, none of the old ring's taken for its own."""
    old = Rig(True)
    old.run_sine(6_000)
    drive = old.link.drive
    drive.run_on(0.5)                                  # the old daemon is gone: 0.5 s pass
    assert drive.drive_faults == Fault.COMMAND_HORIZON_EXHAUSTED
    new = Rig(True)
    new.link = old.link                                # same drive, new master from SYNC 0
    for _ in range(30):
        new.cycle()
    # the new master splits once the drive has answered: it hears the drive's fault by name
    assert new.core.faults == Fault.DRIVE_FAULT | Fault.COMMAND_HORIZON_EXHAUSTED
    assert new.core.drive_state is DriveState.FAULT
    new.cycle([(m.ClearFault(), 1)])
    for _ in range(60):
        new.cycle()
    assert drive.state is DriveState.SWITCH_ON_DISABLED and not drive.drive_faults
    new.cycle([(m.Enable(), 2)])
    for _ in range(20):
        new.cycle()
    target = round(new.core.y_m + 0.003, 6)
    new.cycle([(m.Move(target, 0.05, 1.0), 3)])
    for _ in range(2_000):
        new.cycle()
    assert new.core.faults == Fault.NONE and drive.state is DriveState.OPERATION_ENABLED
    assert abs(new.rows[-1].y_m - target) < 5e-6
    assert new.core.lost_samples == 0
    cycles = [r.cycle for r in new.rows]
    assert cycles == sorted(cycles) and cycles[-1] == new.n - 2


@pytest.mark.parametrize("late", [300, 400])
def test_a_late_batch_of_commands_is_caught_up_each_at_its_own_sync(late):
    """The drive's node fell 120 or 160 ms behind (more than the horizon) and takes the
    commands at once: each one's horizon loads at its own SYNC while every sample of the gap
    is stepped, so the horizon never runs out, the law's SYNC never jumps ahead of the plant's
    time, and every sample is tracked as if the commands had come in time."""
    rig = Rig(True, {"safety": {"watchdog_s": 0.5}})   # the master waits longer than the horizon
    rig.run_sine(6_000)
    drive, core = rig.link.drive, rig.core
    for _ in range(late):                              # the master sends, the drive is late
        cmd = core.cycle(rig.n, None, [])
        drive.command(cmd.head, cmd.elements())
        rig.n += 1
    fb = drive.sync()                                  # one SYNC for the newest, as a node does
    assert not drive.drive_faults and drive.state is DriveState.OPERATION_ENABLED
    assert fb.sync == rig.n - 1
    for _ in range(200):
        rig.cycle()
    assert rig.core.faults == Fault.NONE and rig.core.lost_samples == 0
    assert max(abs(r.e_m) for r in rig.rows if r.cycle >= 6_000) < 10e-6


def test_a_starved_node_that_ran_on_takes_its_late_commands_as_the_same_masters():
    """The twin's process was starved for 40 ms: its silence watcher ran the drive on by
    itself first, then the commands queued meanwhile are taken, each far behind the drive's
    grid. They are the same master's (their SYNCs go on from its last one), not a new
    master's: the horizon stays whole, and a 60 ms silence of the master after that is
    ridden through, as any silence the horizon covers."""
    rig = Rig(True)
    rig.run_sine(6_000)
    drive, core = rig.link.drive, rig.core
    assert drive.run_on(0.040) == 100                  # the watcher woke first
    queued = [core.cycle(rig.n + k, None, []) for k in range(100)]
    rig.n += 100
    for cmd in queued:                                 # then the receive thread took these
        drive.command(cmd.head, cmd.elements())
        drive.sync()
    assert drive.law.remaining(drive.grid) > 200
    for _ in range(100):
        rig.cycle()
    rig.run_sine(8_000, {rig.n + 50: round(0.060 / T)})
    assert not rig.faults(), rig.faults()
    assert rig.core.lost_samples == 0


def test_the_horizon_streamed_while_disabled_is_held_at_the_enable():
    """A disabled drive keeps the horizon its master streams (it only forgets its feedback
    history and any stop of its own): the SYNCs right after a second Enable are covered as
    far as any others, so a master silent for 40 ms as the drive enables changes nothing."""
    rig = Rig(True)
    rig.run_sine(1_000)
    rig.cycle([(m.Disable(), 3)])
    for _ in range(50):
        rig.cycle()
    drive = rig.link.drive
    assert drive.state is DriveState.SWITCH_ON_DISABLED
    assert drive.law.remaining(drive.grid + 1) > 200
    rig.cycle([(m.Enable(), 4)])
    while drive.state is not DriveState.OPERATION_ENABLED:
        rig.cycle()
    assert drive.law.remaining(drive.grid + 1) > 200
    rig.n += round(0.040 / T)
    for _ in range(300):
        rig.cycle()
    assert not rig.faults(), rig.faults()
    assert rig.core.state is DriveState.OPERATION_ENABLED


def test_a_fault_clear_is_not_undone_by_the_answers_still_in_flight():
    """After the drive's own stop, Disable and ClearFault: answers the drive sent before it
    took the fault reset still name COMMAND_HORIZON_EXHAUSTED (here, one cycle late, as over
    a network); they do not raise it again, and the axis enables."""
    rig = Rig(True)
    rig.run_sine(8_000, {6_000: 750})
    assert rig.core.faults == Fault.COMMAND_HORIZON_EXHAUSTED
    late = [rig.link.receive(0.0)]

    def cycle(commands=()):                           # every answer one cycle late
        late.append(rig.link.receive(0.0))
        cmd = rig.core.cycle(rig.n, late.pop(0), list(commands))
        rig.link.send(cmd)
        rig.core.split_rows.clear()
        rig.n += 1

    cycle([(m.Disable(), 5)])
    for _ in range(50):
        cycle()
    cycle([(m.ClearFault(), 6)])
    for _ in range(50):
        cycle()
    assert rig.core.faults == Fault.NONE, rig.faults()
    cycle([(m.Enable(), 7)])
    for _ in range(50):
        cycle()
    assert rig.core.state is DriveState.OPERATION_ENABLED and not rig.core.faults


def _enabled_holding() -> Rig:
    rig = Rig(True)
    for _ in range(5):
        rig.cycle()
    rig.cycle([(m.Enable(), 1)])
    for _ in range(300):
        rig.cycle()
    return rig


def _moved_from_its_start(rig: Rig, quiet: Rig) -> None:
    """The move's rows are one contiguous run from rest, tracked as ``quiet``'s move."""
    assert not rig.faults(), rig.faults()
    moving = [r for r in rig.rows if r.flags & SampleFlags.TRAJECTORY_ACTIVE]
    cycles = [r.cycle for r in moving]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert moving[0].y_d_m < 1e-7                      # from rest at 0, not k samples into it
    baseline = [r.e_m for r in quiet.rows if r.flags & SampleFlags.TRAJECTORY_ACTIVE]
    assert [r.e_m for r in moving] == pytest.approx(baseline, abs=1e-9)


def _move_after(lead: bool) -> Rig:
    rig = _enabled_holding()
    drive = rig.link.drive
    if lead:
        rig.n += 25                                    # the master was silent for 10 ms,
        assert drive.run_on(0.030) == 75               # its commands 20 ms late at the drive
    for _ in range(3):
        rig.cycle()
    assert (drive.grid > rig.n) is lead                # the drive is ahead of the master
    rig.cycle([(m.Move(0.002, 0.5, 12.0), 2)])
    for _ in range(1_000):
        rig.cycle()
    return rig


def test_a_trajectory_accepted_while_the_drive_runs_ahead_starts_after_what_it_ran():
    """After a silence the drive ran on by itself, its grid ahead of the master's: a Move
    accepted then starts at the SYNC after the newest the drive has run (it cannot run again
    the SYNCs it ran), so the drive tracks it from its start, with no jump of y_d (which
    lost the axis: |e| 1.7 mm), exactly as the same move without the lead."""
    _moved_from_its_start(_move_after(True), _move_after(False))


def test_a_trajectory_whose_command_came_after_its_start_begins_later_on_the_drive():
    """The cycle that accepted a move was slow and its commands came late: the drive ran
    the move's first SYNCs with the hold it held. The master hears it from the drive's
    samples and starts the move again after them, so the drive runs it from its start: no
    jump of y_d, the rows of the move one contiguous run, tracked as the same move on time."""
    rig = _enabled_holding()
    drive, core = rig.link.drive, rig.core
    move = core.cycle(rig.n, rig.link.receive(0.0), [(m.Move(0.002, 0.5, 12.0), 2)])
    assert drive.run_on(0.030) == 75                   # 30 ms pass before it arrives
    rig.n += 75
    drive.command(move.head, move.elements())
    drive.sync()
    for _ in range(1_000):
        rig.cycle()
    assert core.restarted_segments == 1
    _moved_from_its_start(rig, _move_after(False))


def _move_refused_after_enable(answered: bool) -> Rig:
    """Enable and Move in one cycle (after 5 answered cycles, or before any); the command
    that begins the move arrives 30 ms late, after the drive has run its first SYNCs on by
    itself, so the drive refuses it (``discontinuous``)."""
    rig = Rig(True)
    drive, core = rig.link.drive, rig.core
    for _ in range(5 if answered else 0):   # not answered: before the exchange has split
        rig.cycle()
    rig.cycle([(m.Enable(), 1), (m.Move(0.002, 0.5, 12.0), 2)])
    while not core.closed:
        cmd = core.cycle(rig.n, rig.link.receive(0.0), [])
        if core.closed:                                  # the command that begins the move
            assert drive.run_on(0.030) == 75             # 30 ms pass before it arrives
            rig.n += 75
        rig.link.send(cmd)
        rig.n += 1
        assert rig.n < 1_000
    return rig


@pytest.mark.parametrize("answered", [True, False])
def test_a_trajectory_accepted_with_the_enable_is_started_again_when_the_drive_refused_it(answered):
    """Enable and Move in one cycle: the move has no segment before it (the loop was open)
    and begins when the loop closes. That cycle's command came 30 ms late, after the drive,
    just enabled, had run its first SYNCs on by itself with the hold it held, so it refused
    the move. The master hears it from the samples and starts the move again after them,
    holding where the drive was until then: the move runs from its start and no horizon
    runs out (it did: the master streamed the refused move until COMMAND_HORIZON_EXHAUSTED),
    whether the drive had answered before the Enable or not."""
    rig = _move_refused_after_enable(answered)
    drive, core = rig.link.drive, rig.core
    for _ in range(2_000):
        rig.cycle()
    assert (drive.law.discontinuous, core.restarted_segments, rig.faults()) == (1, 1, [])
    assert not rig.faults(), rig.faults()
    moving = [r for r in rig.rows if r.flags & SampleFlags.TRAJECTORY_ACTIVE]
    cycles = [r.cycle for r in moving]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert abs(moving[0].y_d_m) < 1e-7 and moving[-1].y_d_m == pytest.approx(0.002, abs=1e-6)
    assert max(abs(r.e_m) for r in moving) < 20e-6


def _kicked(split: bool, ks_max: float) -> tuple[float, float]:
    """An impact mid-sinusoid (the stage's velocity +0.1 m/s at once): max |e| after it, and
    max |e| over its last 0.2 s of 1.2 s."""
    rig = Rig(split, {"law": {"name": "DCARC1", "robust": {"ks_max": ks_max}}})
    rig.run_sine(6_000)
    state = rig.link.plant.state
    rig.link.plant.state = state._replace(v_mps=state.v_mps + 0.1)
    while rig.n < 9_000:
        rig.cycle()
    after = [abs(r.e_m) for r in rig.rows if r.cycle > 6_000]
    return max(after), max(after[-500:])


def test_closed_on_the_drives_own_position_the_robust_gain_needs_no_cap_of_40():
    """The cap on k_s' (40 V/(m/s)) is for a loop that acts a cycle after its measurement;
    the split drive acts on the SYNC's own position (stable to 255 for the linear loop).
    After an impact, k_s' up to 200 recovers faster with the split (seen: max |e| 64 µm
    against 105 µm at 40, both back under 1 µm), while the plain loop at 100 keeps ringing
    (seen: 69-88 µm a second later): the cap stays for it."""
    capped, freer = _kicked(True, 40.0), _kicked(True, 200.0)
    assert freer[0] < 0.8 * capped[0] and freer[1] < 2e-6 and capped[1] < 2e-6
    plain = _kicked(False, 100.0)
    assert plain[1] > 20e-6


def test_an_axis_disabled_while_moving_enables_where_it_came_to_rest():
    """Disabled at speed, the stage coasts on; the hold streamed to the drive while it is
    disabled follows the measured position, so at the next Enable the drive holds where the
    stage is, not where it was disabled (a 3 mm TRACKING_ERROR at the enable, seen)."""
    rig = Rig(True)
    rig.run_sine(3_000)
    rig.cycle([(m.Disable(), 3)])
    for _ in range(1_500):
        rig.cycle()
    assert rig.core.state is DriveState.SWITCH_ON_DISABLED
    rig.cycle([(m.Enable(), 4)])
    for _ in range(500):
        rig.cycle()
    assert not rig.faults(), rig.faults()
    assert rig.core.state is DriveState.OPERATION_ENABLED


def test_the_drives_refusal_counts_survive_a_new_master():
    """The counts of horizon commands the drive refused (the log line of its own stop gives
    them) are the drive's since it started: a new master, whose first horizon starts a new
    law on the drive, leaves the refusal of the old master's move counted."""
    rig = _move_refused_after_enable(True)
    drive = rig.link.drive
    for _ in range(200):
        rig.cycle()
    old_law = drive.law
    assert old_law.discontinuous == 1 and drive.refused == (old_law.overtaken, 1)
    drive.run_on(0.5)                                  # the old master is gone
    new = Rig(True)
    new.link = rig.link                                # same drive, a new master from SYNC 0
    for _ in range(30):
        new.cycle()
    assert drive.law is not old_law and drive.law.discontinuous == 0
    assert drive.refused == (old_law.overtaken + drive.law.overtaken, 1)
