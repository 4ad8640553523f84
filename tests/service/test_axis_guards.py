"""The core's guards that need no drive, by hand: an Enable with no drive on the link, a law
that raises, the daemon's own stop, and an extension judged against this axis's sample
period. Sans-IO; every expected time, text and value is derived from the rows fed in."""
from __future__ import annotations

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.enums import EventKind, Fault, MessageType, Reason
from arcdrive.service.law import Command

from axis_hand import S, T, Hand, StubLaw, enabled, make

WATCHDOG_CYCLES = 10
NO_DRIVE = ("no drive has answered on axis 'x' since the daemon started (state NOT_READY): "
            "start the drive or twin, check its link, and enable once `arcdrive status` shows "
            "SWITCH_ON_DISABLED")


def _silent_core():
    return make(safety={"watchdog_s": WATCHDOG_CYCLES * T})


@pytest.mark.parametrize("silent", [WATCHDOG_CYCLES - 1, WATCHDOG_CYCLES])
def test_an_enable_waits_for_a_drive_until_the_watchdog_time_and_is_refused_from_it(silent):
    """Within the watchdog time of the daemon's start a silent link may still bring its drive:
    the Enable is accepted and the watchdog timed from it. From that time on (n T equal to
    watchdog_s included) it is refused, saying what to do."""
    hand = Hand(_silent_core())
    for _ in range(silent):
        hand.cycle(None)
    hand.cycle(None, 0, [(m.Enable(), 7)])
    n = silent
    if silent == WATCHDOG_CYCLES:
        assert hand.ev(n) == [m.Event(n * T, EventKind.COMMAND_REJECTED,
                                      reason=Reason.NOT_ALLOWED_IN_STATE,
                                      command=MessageType.ENABLE, command_seq=7, text=NO_DRIVE)]
        assert not hand.core.armed
        return
    assert hand.ev(n) == [m.Event(n * T, EventKind.COMMAND_ACCEPTED, command=MessageType.ENABLE,
                                  command_seq=7)]
    assert hand.core.armed
    while hand.n < n + WATCHDOG_CYCLES:
        hand.cycle(None)
        assert hand.core.faults == Fault.NONE, hand.n
    hand.cycle(None)                          # watchdog_s after the Enable, still silent
    assert hand.core.faults == Fault.FEEDBACK_WATCHDOG
    [ev] = hand.ev(n + WATCHDOG_CYCLES)
    assert ev.kind is EventKind.FAULT_RAISED and ev.t_s == (n + WATCHDOG_CYCLES) * T


def test_a_law_that_raises_faults_law_error_at_its_cycle_and_the_axis_gets_no_force():
    calls = []

    def answer(y_m, ref):
        calls.append(ref)
        if len(calls) == 2:
            raise ValueError("boom")
        return Command(0.25, y_m - ref.y_m, 0.5, 0.0, 0.0)

    hand = enabled(make(lockstep=True), y_um=3, law=StubLaw(answer=answer))
    assert hand.sent[-1].u_v == 0.25          # the first step, at the cycle the loop closed
    hand.cycle(S.OPERATION_ENABLED, 3)
    n = hand.n - 1
    assert hand.core.faults == Fault.LAW_ERROR
    assert hand.ev(n) == [m.Event(n * T, EventKind.FAULT_RAISED, faults=Fault.LAW_ERROR,
                                  text="the DCARC1 law raised ValueError: boom")]
    assert hand.sent[-1].u_v == 0.0 and not hand.core.closed
    row = hand.rows[-1]
    assert (row.u_v, row.e_m, row.p_m_s) == (0.0, 0.0, 0.0)
    assert hand.sent[-1].controlword & 0x0F != cia402.CW_ENABLE_OPERATION & 0x0F


def test_the_daemons_stop_is_announced_once_at_the_next_cycle_and_disables_the_axis():
    hand = enabled(make(lockstep=True), law=StubLaw(u_v=0.25))
    hand.core.safe_stop()
    hand.cycle(S.OPERATION_ENABLED)
    n = hand.n - 1
    assert hand.ev(n) == [m.Event(n * T, EventKind.SHUTDOWN,
                                  text="the daemon is stopping: axis disabled at 0 V")]
    assert hand.sent[-1].u_v == 0.0 and hand.core.idle
    hand.cycle(S.OPERATION_ENABLED)
    assert hand.ev(n + 1) == []               # once


@pytest.mark.parametrize(("period_s", "refusal"), [
    (T, None),
    (1e-3, "extensions[0] (time_periodic sin frequency_hz = 600 Hz): "
           "frequency_hz = 600.0 is outside (0, 500) Hz (below the loop's Nyquist frequency "
           "1 / (2 T_s), T_s = 0.001 s)")])
def test_a_time_periodic_extension_is_judged_against_this_axis_sample_period(period_s, refusal):
    """600 Hz is below the Nyquist frequency of T_s = 0.4 ms (1,250 Hz), above that of 1 ms."""
    spec = m.BasisSpec(EffectKind.TIME_PERIODIC, Term.SIN, 600.0, 0.0, -1.0, 1.0, 10.0)
    hand = Hand(make(period_s=period_s))
    hand.cycle(S.SWITCH_ON_DISABLED, 0, [(m.LawExtensions((spec,)), 3)])
    [ev] = hand.ev(0)
    if refusal is None:
        assert ev.kind is EventKind.COMMAND_ACCEPTED and hand.core.extensions == (spec,)
    else:
        assert (ev.kind, ev.reason, ev.text) == (EventKind.COMMAND_REJECTED, Reason.INFEASIBLE,
                                                 refusal)
        assert hand.core.extensions == ()


def _split_core():
    """A real-time core on a link that carries the split exchange, one exchange per period:
    its first answer (plain, at cycle 1) gives it a position, and from that cycle on it
    streams horizons (the exchange begins at SYNC 1)."""
    core = make(lockstep=False)
    core.split_ok, core.split_every = True, 1
    hand = Hand(core)
    hand.cycle(None)
    hand.cycle(S.SWITCH_ON_DISABLED, 5)
    assert core.exchange_split and core._split.start_n == 1
    return hand


def _answer(sync: int, faults: Fault = Fault.NONE) -> m.DriveHorizonFeedback:
    """The drive's split answer to SYNC ``sync``: disabled, at 5 µm, holding 200 elements."""
    return m.DriveHorizonFeedback(sync & 0xFFFF, cia402.statusword(S.SWITCH_ON_DISABLED), 5,
                                  sync, 200, 0, faults, ())


def test_a_drive_that_ran_its_horizon_out_is_named_the_cycle_its_answer_says_so():
    hand = _split_core()
    hand.cycle(fb=_answer(1, Fault.COMMAND_HORIZON_EXHAUSTED))
    n = hand.n - 1
    assert hand.core.faults == Fault.COMMAND_HORIZON_EXHAUSTED
    assert hand.ev(n) == [m.Event(n * T, EventKind.FAULT_RAISED,
                                  faults=Fault.COMMAND_HORIZON_EXHAUSTED,
                                  text="the drive's horizon ran out (no command for longer than "
                                       "it covers) and the drive stopped the axis itself")]


def test_a_split_answer_to_an_exchange_before_this_one_is_stale_and_ignored():
    """An answer to a SYNC before the exchange began (a master before this one, a late
    frame) is counted stale once and acted on in nothing, not even the fault it carries."""
    hand = _split_core()
    stale = hand.core.stale
    hand.cycle(fb=_answer(0, Fault.COMMAND_HORIZON_EXHAUSTED))
    assert hand.core.stale == stale + 1 and hand.core.faults == Fault.NONE
    hand.cycle(fb=_answer(2))                 # one of this exchange's: taken
    assert hand.core.stale == stale + 1 and hand.core.drive_state is S.SWITCH_ON_DISABLED
