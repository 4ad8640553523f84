"""Each drive-link fault against its written threshold (drive/FAULTS.md), in-process and
lockstep behind ``FaultyLink``: deterministic, no network. T_s = 0.4 ms, watchdog 3 cycles."""
from __future__ import annotations

import math

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.enums import DriveState, EventKind, Fault
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.drive.faults import FaultPlan, FaultyLink
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.twin import Stage

from fault_rig import T, events, faulty_run, telemetry
from arcdrive.protocol.can.cyclic import CW_LOCKSTEP

# these rigs run lockstep: every command carries the lockstep bit (protocol.can.cyclic)
LOCKSTEP_DISABLE = cia402.CW_DISABLE_VOLTAGE | CW_LOCKSTEP

SINE = m.Sinusoid(0.05, 4.0, 0.0, 2.0)
CLEAN_E_MAX_M = 4.8e-6          # the clean run's max |e| over the sinusoid (measured 4.77 µm,
# the sinusoid ramping out as it ramps in; 4.11 µm with no ramp out)


def tracked(items):
    return [s for s in telemetry(items) if s.flags & F.TRAJECTORY_ACTIVE]


def max_e(items):
    return max(abs(s.e_m) for s in tracked(items))


def assert_safe_after(drive, k, end=None):
    """From command k (to ``end``): zero volts; the drive walked to disabled and stays there."""
    assert all(c.u_v == 0.0 for c in drive.sent[k:end])
    assert drive.sent[k].controlword == LOCKSTEP_DISABLE
    assert DriveState.OPERATION_ENABLED not in drive.states[k + 1:end]


@pytest.mark.parametrize("burst", [1, 2])
def test_losing_up_to_2_consecutive_frames_rides_through(burst):
    plan = FaultPlan(blackouts=tuple((1500 + 300 * i, burst) for i in range(10)))
    core, drive, link, items, _ = faulty_run(plan, Stage(), 6000, [m.Enable(), SINE])
    assert link.injected["blackout_lost"] == 10 * burst
    assert not events(items, EventKind.FAULT_RAISED) and not core.faults
    assert len(tracked(items)) == 5000                      # the whole 2 s sinusoid ran
    assert max_e(items) <= CLEAN_E_MAX_M                    # extrapolated: no visible cost
    rows = telemetry(items)
    blind = [s for s in rows if s.flags & F.NO_POSITION]    # before the drive's first answer
    assert blind == rows[:len(blind)] and len(blind) <= 2
    stale = [s for s in rows if s.flags & F.FEEDBACK_STALE and not s.flags & F.NO_POSITION]
    assert len(stale) == 10 * burst


def test_losing_3_consecutive_frames_faults_safely_then_clear_fault_recovers():
    clear = {4000: lambda intake, core: intake.submit("x", m.ClearFault(), 40),
             4100: lambda intake, core: intake.submit("x", m.Enable(), 41),
             4200: lambda intake, core: intake.submit("x", m.Move(0.0, 0.1, 1.0), 42)}
    core, drive, link, items, _ = faulty_run(FaultPlan(blackouts=((1500, 3),)), Stage(), 7000,
                                             [m.Enable(), SINE], clear)
    [raised] = events(items, EventKind.FAULT_RAISED)
    assert raised.faults == Fault.FEEDBACK_WATCHDOG
    k = round(raised.t_s / T)
    assert k == 1501 + 2                  # receive call 1500 is cycle 1501; the 3rd miss faults
    assert_safe_after(drive, k, end=4100)
    assert drive.states[4000] is DriveState.SWITCH_ON_DISABLED
    assert events(items, EventKind.FAULT_CLEARED)
    accepted = {e.command_seq for e in events(items, EventKind.COMMAND_ACCEPTED)}
    assert {40, 41, 42} <= accepted
    again = [s for s in tracked(items) if s.cycle > 4200]
    assert len(again) > 500 and max(abs(s.e_m) for s in again) < 10e-6   # tracks again
    assert abs(telemetry(items)[-1].y_m) < 5e-6                          # and gets there
    assert not core.faults


def test_random_loss_capped_at_2_in_a_row_rides_through_even_at_20_percent():
    plan = FaultPlan(loss_p=0.2, max_consecutive_loss=2, seed=1)
    core, drive, link, items, _ = faulty_run(plan, Stage(), 6000, [m.Enable(), SINE])
    assert link.injected["lost"] > 1000
    assert not core.faults and len(tracked(items)) == 5000
    assert max_e(items) < 12e-6                             # measured 9.9 µm


def test_faults_are_a_deterministic_function_of_the_seed():
    plan = FaultPlan(loss_p=0.1, duplicate_p=0.05, reorder_p=0.05, corrupt_p=0.01, seed=9)
    runs = [faulty_run(plan, Stage(), 2000, [m.Enable(), SINE]) for _ in range(2)]
    (_, a, la, _, _), (_, b, lb, _, _) = runs
    assert la.injected == lb.injected and la.injected_total > 0
    assert [c.u_v for c in a.sent] == [c.u_v for c in b.sent]


@pytest.mark.parametrize("delay, e_max_m", [(1, 5.6e-6), (2, 6.6e-6)])
def test_feedback_delayed_by_up_to_2_cycles_rides_through(delay, e_max_m):
    core, drive, link, items, _ = faulty_run(FaultPlan(delay_cycles=delay), Stage(), 6000,
                                             [m.Enable(), SINE])
    assert not core.faults and len(tracked(items)) == 5000
    assert max_e(items) < e_max_m   # measured 5.46 µm, 6.46 µm (4.6, 5.9 with no ramp out of
    # the sinusoid; the clean run is 4.77 µm)


def test_feedback_delayed_by_3_cycles_is_too_old_to_close_the_loop_on_and_faults():
    """Above the threshold: every frame is older than MAX_DELAY_CYCLES, so none is acted on;
    the watchdog counts the time since the last usable one and stops the axis safely."""
    core, drive, link, items, _ = faulty_run(FaultPlan(delay_cycles=3), Stage(), 6000,
                                             [m.Enable(), SINE])
    raised = events(items, EventKind.FAULT_RAISED)
    assert [e.faults for e in raised] == [Fault.FEEDBACK_WATCHDOG] and core.late > 0
    assert all(math.isfinite(c.u_v) and abs(c.u_v) <= 10.0 for c in drive.sent)
    assert_safe_after(drive, round(raised[0].t_s / T))


@pytest.mark.parametrize("plan", [FaultPlan(duplicate_p=0.05, seed=2),
                                  FaultPlan(reorder_p=0.05, seed=3)], ids=["dup", "reorder"])
def test_duplicated_or_reordered_frames_that_reach_the_loop_are_dropped_by_their_sync(plan):
    """A link without a freshness check (FaultyLink above the receive path) hands old frames
    to the axis core, which orders them by their SYNC: a duplicate is stale, an overtaken one
    arrives a cycle late and is compared with y_d at its own SYNC. The run tracks as a clean
    one does (max e 4.2 µm in lockstep, FAULTS.md)."""
    core, drive, link, items, _ = faulty_run(plan, Stage(), 6000, [m.Enable(), SINE])
    assert link.injected_total > 200
    assert not core.faults and len(tracked(items)) == 5000
    assert max_e(items) < 6e-6                              # measured 4.3 µm, 4.9 µm
    assert max(abs(c.u_v) for c in drive.sent) <= 1.5       # measured 1.32 V: no kick
    if plan.duplicate_p:
        assert core.stale > 0


@pytest.mark.parametrize("seed", range(6))
def test_corrupted_frames_never_crash_and_every_fault_ends_at_zero_volts(seed):
    core, drive, link, items, _ = faulty_run(FaultPlan(corrupt_p=0.01, seed=seed), Stage(),
                                             6000, [m.Enable(), SINE])
    assert link.injected["corrupt_rejected"] > 0            # the codec refused these: lost
    assert all(math.isfinite(c.u_v) and abs(c.u_v) <= 10.0 for c in drive.sent)
    raised = events(items, EventKind.FAULT_RAISED)
    if raised:                                              # a corrupted position or status
        # a corrupted position beyond the following-error window trips TRACKING_ERROR first
        assert raised[0].faults & (Fault.STROKE_LIMIT | Fault.DRIVE_FAULT | Fault.FEEDBACK_WATCHDOG
                                   | Fault.TRACKING_ERROR)
        assert_safe_after(drive, round(raised[0].t_s / T))


@pytest.mark.parametrize("seed", range(8))
def test_any_mix_of_faults_keeps_the_invariants(seed):
    """Random plans: never a crash, never a non-finite or out-of-limit u, every fault followed
    by zero volts and a disabled drive, never motion without an accepted Enable."""
    import random
    r = random.Random(seed)
    plan = FaultPlan(loss_p=r.uniform(0, 0.3), delay_cycles=r.randint(0, 2),
                     duplicate_p=r.uniform(0, 0.1), reorder_p=r.uniform(0, 0.1),
                     corrupt_p=r.uniform(0, 0.02), command_loss_p=r.uniform(0, 0.05), seed=seed)
    core, drive, link, items, _ = faulty_run(plan, Stage(), 3000, [m.Enable(), SINE])
    assert all(math.isfinite(c.u_v) and abs(c.u_v) <= 10.0 for c in drive.sent)
    raised = events(items, EventKind.FAULT_RAISED)
    if raised:
        assert_safe_after(drive, round(raised[0].t_s / T))


def test_the_exit_path_bypasses_the_faults():
    inner = InProcessDrive(Stage())
    link = FaultyLink(inner, FaultPlan(command_loss_p=1.0))
    link.send(m.DriveCommand(seq=1, controlword=cia402.CW_SHUTDOWN, u_v=0.0))
    assert link.injected["commands_lost"] == 1 and inner._fb is None
    link.disable(2)
    assert inner._fb is not None and inner._fb.seq == 2      # disable reached the drive
