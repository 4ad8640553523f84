"""Which feedback rows ``AxisCore`` acts on, to the cycle, from hand-built rows: stale frames
(a SYNC not newer than the last taken), late frames (older than MAX_DELAY_CYCLES), the 16-bit
seq and 32-bit row-cycle wraps, the telemetry row each cycle yields in either cycle semantics,
the watchdog's text, and the soft stroke's bounds. Sans-IO, no drive, a stand-in law."""
from __future__ import annotations

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.enums import EventKind, Fault, MessageType
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.loop.axis import MAX_DELAY_CYCLES

from axis_hand import EN, S, T, Hand, StubLaw, enabled, make, row

WATCHDOG_TEXT_3T = "no drive feedback for 1.2 ms (safety.watchdog_s = 1.2 ms)"
OK = F.ENABLED


def test_a_duplicate_or_overtaken_frame_is_stale_holds_the_command_and_flags_the_row():
    law = StubLaw(us=[0.1, 0.2, 0.3])
    hand = enabled(make(), law=law)                # cycle 3 took the row of SYNC 2 (at 3)
    hand.cycle(EN, 4)                              # cycle 4: SYNC 3, fresh
    hand.cycle(None, fb=row(3, EN, 5))             # cycle 5: SYNC 3 again
    hand.cycle(None, fb=row(2, EN, 6))             # cycle 6: SYNC 2, overtaken
    assert (hand.core.stale, hand.core.missed) == (2, 2)
    hand.cycle(EN, 7)                              # cycle 7: SYNC 6, fresh
    assert (hand.core.stale, hand.core.missed, hand.core.late) == (2, 0, 0)
    assert [c.u_v for c in hand.sent[3:]] == [0.1, 0.2, 0.2, 0.2, 0.3]
    assert [s[2] for s in law.steps] == [None, None, 3 * T]   # 3 grid steps since SYNC 3
    assert [r.flags for r in hand.rows[3:]] == [OK, OK, OK | F.FEEDBACK_STALE,
                                                OK | F.FEEDBACK_STALE, OK]
    y4 = row(0, y_um=4).y_m
    assert [r.y_m for r in hand.rows[4:]] == [y4, y4, y4, row(0, y_um=7).y_m]


@pytest.mark.parametrize("lockstep", [True, False])
def test_a_frame_at_most_max_delay_cycles_old_is_acted_on_and_one_older_is_late(lockstep):
    """Lockstep, the row of SYNC s is the position at s + 1; synchronous, at s. Cycle n acts on
    a position at most MAX_DELAY_CYCLES = 2 grid steps old."""
    assert MAX_DELAY_CYCLES == 2
    shift = 1 if lockstep else 0                   # grid index of the row of SYNC s: s + shift
    law = StubLaw()
    hand = enabled(make(lockstep), law=law)        # closed at cycle 3 on the position at 2 + shift
    hand.cycle(None)
    hand.cycle(None)
    hand.cycle(None, fb=row(4 - shift, EN, 44))    # cycle 6: position at 4, 2 cycles old
    hand.cycle(None)
    hand.cycle(None, fb=row(5 - shift, EN, 55))    # cycle 8: position at 5, 3 cycles old
    assert (hand.core.late, hand.core.stale, hand.core.missed) == (1, 0, 2)
    hand.cycle(EN, 88)                             # cycle 9: the row of SYNC 8, on time
    first, last = 2 + shift, 8 + shift
    assert [s[1].t_s for s in law.steps] == [first * T, 4 * T, last * T]   # loop time of each y
    assert [s[0] for s in law.steps] == [0.0, row(0, y_um=44).y_m, row(0, y_um=88).y_m]
    assert [s[2] for s in law.steps] == [None, None if lockstep else 2 * T, (last - 4) * T]
    # rows of cycles 6, 8, 9 (r = n - 1 + shift): only the last holds the position at its r
    r6, r8, r9 = hand.rows[6], hand.rows[8], hand.rows[9]
    assert r6.y_m == row(0, y_um=44).y_m and r6.flags == OK | F.FEEDBACK_STALE
    assert r8.y_m == row(0, y_um=44).y_m and r8.flags == OK | F.FEEDBACK_STALE
    assert r9.y_m == row(0, y_um=88).y_m and r9.flags == OK and r9.cycle == last


def test_late_frames_from_a_drive_arm_the_watchdog_from_the_first_one():
    """A drive that answers, but only with frames too old to act on: the silence is timed from
    its first answer, and an enabled axis faults 3 cycles later (watchdog 3 T)."""
    hand = Hand(make(safety={"watchdog_s": 3 * T}))
    hand.cycle(None, fb=row(-4), commands=[(m.Enable(), 1)])     # position at -3: 3 cycles old
    for n in range(1, 5):
        hand.cycle(None, fb=row(n - 4))
    assert hand.core.late == 5 and hand.core.armed and hand.core.missed == 5
    assert hand.events() == {
        0: [m.Event(0.0, EventKind.COMMAND_ACCEPTED, command=MessageType.ENABLE, command_seq=1)],
        3: [m.Event(3 * T, EventKind.FAULT_RAISED, faults=Fault.FEEDBACK_WATCHDOG, text=WATCHDOG_TEXT_3T)]}
    assert hand.core.y_m is None and hand.core.drive_state is S.NOT_READY
    none = F.FEEDBACK_STALE | F.NO_POSITION                      # no position was ever taken
    assert [r.flags for r in hand.rows] == [none] * 3 + [none | F.FAULT] * 2


def test_the_watchdog_fault_row_is_stale_and_faulted_and_the_silent_rows_before_keep_enabled():
    law = StubLaw(u_v=0.3)
    hand = enabled(make(safety={"watchdog_s": 3 * T}), law=law)  # last fresh row at cycle 3
    for _ in range(4):
        hand.cycle(None)                                         # cycles 4-7
    assert hand.events()[6] == [m.Event(6 * T, EventKind.FAULT_RAISED,
                                        faults=Fault.FEEDBACK_WATCHDOG, text=WATCHDOG_TEXT_3T)]
    assert [r.flags for r in hand.rows[4:]] == [OK | F.FEEDBACK_STALE] * 2 + \
        [F.FEEDBACK_STALE | F.FAULT] * 2
    assert [(c.u_v, c.controlword) for c in hand.sent[4:]] == \
        [(0.3, cia402.CW_ENABLE_OPERATION | hand.mode)] * 2 + [(0.0, cia402.CW_DISABLE_VOLTAGE | hand.mode)] * 2
    assert len(law.steps) == 1 and hand.core.missed == 4


@pytest.mark.parametrize("lockstep", [True, False])
def test_seq_and_row_cycle_wrap_without_a_gap(lockstep):
    """From cycle 2^32 - 3: the 16-bit seq and the 32-bit row cycle both wrap; every row is
    fresh, the law sees each position once at its own grid index."""
    n0 = 2**32 - 3
    law = StubLaw()
    hand = enabled(make(lockstep), law=law, n0=n0)
    for _ in range(3):
        hand.cycle(EN, 0)
    lag = 0 if lockstep else 1
    assert [c.seq for c in hand.sent] == [65533, 65534, 65535, 0, 1, 2, 3]
    rows = [r for r in hand.rows if r is not None]
    first_r = n0 - lag
    assert [r.cycle for r in rows] == [(first_r + i) & 0xFFFF_FFFF for i in range(len(rows))]
    assert [r.t_s for r in rows] == [(first_r + i) * T for i in range(len(rows))]
    assert all(not r.flags & F.FEEDBACK_STALE for r in rows)
    assert [s[1].t_s for s in law.steps] == [(n0 + 3 + i - lag) * T for i in range(4)]
    assert [s[2] for s in law.steps] == [None] * 4
    assert hand.core.stale == hand.core.late == hand.core.missed == 0
    if not lockstep:                                # the row of SYNC n0 - 1: no command before it
        assert (rows[0].cycle, rows[0].u_v, rows[0].flags) == (n0 - 1, 0.0, F.NONE)


@pytest.mark.parametrize("lockstep", [True, False])
def test_each_row_holds_y_at_its_grid_index_and_the_command_in_force_from_it(lockstep):
    """Row r: y_d, y and e at r, u and its SATURATED/ENABLED flags of the command of cycle r
    (lockstep r = n, synchronous r = n - 1), p of the law's step on y at r."""
    law = StubLaw(us=[0.1, 0.2, 0.3, -0.1], p_mps=0.75)
    hand = enabled(make(lockstep, safety={"u_limit_v": 0.25}), y_um=20, law=law)
    for k in range(4, 7):
        hand.cycle(EN, 10 * k)                   # the row of SYNC k - 1 holds 10 (k) µm
    y = [row(0, y_um=v).y_m for v in (20, 40, 50, 60)]        # y at each step, in order
    y_d = y[0]                                   # closed at cycle 3 on the 20 µm of the walk
    if lockstep:
        expected = [m.TelemetrySample(3 + i, (3 + i) * T, y_d, y[i], y[i] - y_d, u, 0.75, f)
                    for i, (u, f) in enumerate([(0.1, OK), (0.2, OK), (0.25, OK | F.SATURATED),
                                                (-0.1, OK)])]
        assert hand.rows[3:] == expected
        assert hand.rows[0].flags == F.NONE and hand.rows[0].u_v == 0.0
    else:
        expected = [m.TelemetrySample(2, 2 * T, y_d, y[0], y[0] - y_d, 0.0, 0.75, F.NONE)] + [
            m.TelemetrySample(2 + i, (2 + i) * T, y_d, y[i], y[i] - y_d, u, 0.75, f)
            for i, (u, f) in enumerate([(0.1, OK), (0.2, OK), (0.25, OK | F.SATURATED)], start=1)]
        assert hand.rows[3:] == expected
        assert hand.rows[0] is None
    assert [c.u_v for c in hand.sent[3:]] == [0.1, 0.2, 0.25, -0.1]
    assert hand.core.saturated_cycles == 1


@pytest.mark.parametrize("y_um, outside", [(10_000, False), (-10_000, False),
                                           (10_001, True), (-10_001, True)])
def test_the_soft_stroke_includes_its_bounds(y_um, outside):
    hand = Hand(make(safety={"stroke_min_m": -0.01, "stroke_max_m": 0.01}))
    hand.cycle(S.SWITCH_ON_DISABLED, 0)
    hand.cycle(S.SWITCH_ON_DISABLED, y_um)
    if not outside:
        assert hand.events() == {} and hand.core.faults == Fault.NONE
        return
    y = f"{y_um / 1e6:.6g}"
    assert hand.events() == {1: [m.Event(T, EventKind.FAULT_RAISED, faults=Fault.STROKE_LIMIT,
                                         text=f"y = {y} m is outside the soft stroke [-0.01, 0.01] m")]}


@pytest.mark.parametrize("cycles", [3, 10])
def test_the_watchdog_allows_1e_12_s_of_rounding_in_its_comparison(cycles):
    """A watchdog of k T + 1e-12 s still fires on the k-th silent cycle: k T and the configured
    time are compared with 1e-12 s to spare (a product k T is off by a rounding)."""
    hand = enabled(make(safety={"watchdog_s": cycles * T + 1e-12}), law=StubLaw())
    for _ in range(cycles):
        hand.cycle(None)
    [ev] = hand.events()[3 + cycles]
    assert (ev.kind, ev.faults) == (EventKind.FAULT_RAISED, Fault.FEEDBACK_WATCHDOG)


def test_the_watchdog_text_gives_the_silence_to_a_tenth_of_a_millisecond():
    hand = enabled(make(safety={"watchdog_s": 0.1}), law=StubLaw())
    for _ in range(250):
        hand.cycle(None)
    assert hand.events()[3 + 250] == [m.Event((3 + 250) * T, EventKind.FAULT_RAISED,
                                              faults=Fault.FEEDBACK_WATCHDOG,
                                              text="no drive feedback for 100.0 ms "
                                                   "(safety.watchdog_s = 100 ms)")]
