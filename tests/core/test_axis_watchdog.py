"""The feedback watchdog of ``AxisCore`` to the cycle, sans-IO: the core and the in-process
drive stepped by hand, no loop, no clock. With last fresh feedback at cycle n0 and a watchdog
of W cycles, the fault is raised at cycle n0 + W exactly (the W-th cycle with no feedback),
and that cycle's command already carries zero force and the disable."""
from __future__ import annotations

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.can.cyclic import CW_LOCKSTEP
from arcdrive.protocol.enums import DriveState, EventKind, Fault, Reason
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore

from axis_rig import T, make_core
SINE = m.Sinusoid(0.02, 4.0, 0.0, 2.0)


def _core(watchdog_s: float) -> tuple[AxisCore, InProcessDrive]:
    return make_core(watchdog_s)


def _run(core, drive, cycles, dead=(), commands=None):
    """Cycle n gets the feedback of cycle n - 1's command, unless n is in ``dead``. Returns the
    commands sent and, per cycle, the fault events raised in it."""
    commands = commands or {}
    fb, sent, raised = None, [], {}
    for n in range(cycles):
        before = len(core.events)
        cmd = core.cycle(n, None if n in dead else fb, commands.get(n, []))
        faults = [e for e in core.events[before:] if e.kind is EventKind.FAULT_RAISED]
        if faults:
            raised[n] = faults
        drive.send(cmd)
        fb = drive.receive(0.0)
        sent.append(cmd)
    return sent, raised


ENABLE_THEN_SINE = {0: [(m.Enable(), 1)], 20: [(SINE, 2)]}


@pytest.mark.parametrize("watchdog_cycles", [3, 10, 125])
def test_the_watchdog_fires_on_exactly_the_nth_silent_cycle(watchdog_cycles):
    core, drive = _core(watchdog_cycles * T)
    first_silent = 400
    sent, raised = _run(core, drive, first_silent + watchdog_cycles + 20,
                        dead=range(first_silent, 10**6), commands=ENABLE_THEN_SINE)
    k = first_silent + watchdog_cycles - 1      # the W-th cycle without feedback
    assert list(raised) == [k]
    assert [e.faults for e in raised[k]] == [Fault.FEEDBACK_WATCHDOG]
    assert raised[k][0].t_s == pytest.approx(k * T, abs=1e-12)
    assert f"{watchdog_cycles * T * 1e3:.1f} ms" in raised[k][0].text
    assert sent[k - 1].u_v != 0.0                          # force until the cycle before
    assert all(c.u_v == 0.0 for c in sent[k:])
    assert sent[k].controlword == cia402.CW_DISABLE_VOLTAGE | CW_LOCKSTEP
    assert core.state is DriveState.FAULT and core.missed == len(sent) - first_silent


@pytest.mark.parametrize("watchdog_cycles", [3, 125])
def test_one_silent_cycle_short_of_the_watchdog_never_faults(watchdog_cycles):
    """W - 1 silent cycles, one answer, W - 1 again: the watchdog counts from the last fresh
    feedback, so nothing is raised, and the law held its command through each silence. (The
    axis holds position: 50 ms of a held command mid-sinusoid would leave the stroke.)"""
    core, drive = _core(watchdog_cycles * T)
    w = watchdog_cycles - 1
    dead = set(range(400, 400 + w)) | set(range(400 + w + 1, 400 + 2 * w + 1))
    sent, raised = _run(core, drive, 400 + 2 * w + 30, dead=dead, commands={0: [(m.Enable(), 1)]})
    assert raised == {}
    assert core.state is DriveState.OPERATION_ENABLED and core.missed == 0
    # a missed answer holds the last command (as a drive holds its setpoint)
    assert all(sent[n].u_v == sent[399].u_v for n in range(400, 400 + w))


def test_a_disabled_axis_only_counts_the_silence_and_enable_then_faults_at_once():
    core, drive = _core(3 * T)
    sent, raised = _run(core, drive, 60, dead=range(10, 10**6))
    assert raised == {} and core.missed == 50
    core.cycle(60, None, [(m.Enable(), 1)])                 # taken after this cycle's feedback
    assert not core.faults
    cmd = core.cycle(61, None)
    assert [e.faults for e in core.events if e.kind is EventKind.FAULT_RAISED] == \
        [Fault.FEEDBACK_WATCHDOG]
    assert cmd.u_v == 0.0 and cmd.controlword == cia402.CW_DISABLE_VOLTAGE | CW_LOCKSTEP


def test_no_feedback_ever_arms_nothing_until_enable_which_then_times_it():
    """A drive that never answered: the watchdog is not armed until an Enable, which then
    waits the watchdog time for the drive and faults FEEDBACK_WATCHDOG (not a silent
    accept), and never closes a loop."""
    core, drive = _core(3 * T)
    sent, raised = _run(core, drive, 40, dead=range(0, 10**6), commands={1: [(m.Enable(), 1)]})
    assert list(raised) == [4]       # the 3rd silent cycle after the Enable of cycle 1 (as n0 + W)
    assert [e.faults for e in raised[4]] == [Fault.FEEDBACK_WATCHDOG]
    idle, _ = _core(3 * T)
    _, quiet = _run(idle, drive, 40, dead=range(0, 10**6))
    assert quiet == {} and idle.missed == 0 and not idle.armed   # no Enable: nothing armed
    assert all(c.u_v == 0.0 for c in sent)


def test_enable_after_the_watchdog_time_with_no_drive_is_refused():
    core, drive = _core(3 * T)
    for n in range(3):
        core.cycle(n, None)
    core.cycle(3, None, [(m.Enable(), 7)])        # 3 cycles = the watchdog time since start
    refused = [e for e in core.events if e.kind is EventKind.COMMAND_REJECTED]
    assert [(e.reason, e.command_seq) for e in refused] == [(Reason.NOT_ALLOWED_IN_STATE, 7)]
    assert "no drive has answered" in refused[0].text and "NOT_READY" in refused[0].text
    assert not core.faults and core.target is not DriveState.OPERATION_ENABLED


def test_rows_before_the_first_feedback_say_they_hold_no_position():
    core, drive = _core(3 * T)
    rows = []
    fb = None
    for n in range(6):
        cmd = core.cycle(n, fb if n >= 3 else None)
        drive.send(cmd)
        fb = drive.receive(0.0)
        rows.append(core.last_sample)
    assert all(r.flags & F.NO_POSITION and r.flags & F.FEEDBACK_STALE and r.y_m == 0.0
               for r in rows[:3])
    assert not any(r.flags & (F.NO_POSITION | F.FEEDBACK_STALE) for r in rows[3:])


def test_a_safe_stop_is_announced_once_as_shutdown():
    core, drive = _core(3 * T)
    core.cycle(0, None)
    core.safe_stop()
    core.cycle(1, None)
    core.cycle(2, None)
    shutdowns = [e for e in core.events if e.kind is EventKind.SHUTDOWN]
    assert [(e.t_s, e.faults) for e in shutdowns] == [(pytest.approx(T), Fault.NONE)]
