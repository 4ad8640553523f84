"""The drive side of the cyclic exchange (``arcdrive.protocol.can.cyclic``) against hand
calculations on a plant whose position is the sum of the voltages it was stepped with."""
from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arcdrive.protocol.can import cia402
from arcdrive.protocol.can.cyclic import (
    CW_LOCKSTEP, MAX_CATCH_UP_SAMPLES, OVERTAKEN_WINDOW, CyclicDrive, samples_since)
from arcdrive.protocol.enums import DriveState
from arcdrive.protocol.messages import DriveCommand

UM = 1e-6          # one encoder count


class Summing:
    """y after a step = y before + u (in µm per V), so positions count the volts applied."""

    def __init__(self) -> None:
        self.y, self.steps = 0.0, 0

    def step(self, u_V: float) -> float:
        self.y += u_V * UM
        self.steps += 1
        return self.y


def enabled(mode: int = 0) -> tuple[CyclicDrive, Summing]:
    plant = Summing()
    d = CyclicDrive(plant)
    for cw in (cia402.CW_SHUTDOWN, cia402.CW_ENABLE_OPERATION):
        d.command(DriveCommand(seq=0, controlword=cw | mode, u_v=0.0))
    assert d.state is DriveState.OPERATION_ENABLED
    return d, plant


def sync(d: CyclicDrive, seq: int, u: float, mode: int = 0, prepare: bool = True):
    fb = d.exchange(DriveCommand(seq=seq, controlword=cia402.CW_ENABLE_OPERATION | mode, u_v=u))
    if prepare:
        d.prepare()
    return fb


@pytest.mark.parametrize("prepare", [True, False])
def test_synchronous_latches_at_sync_then_applies_the_new_command(prepare):
    d, plant = enabled()
    assert sync(d, 10, 5.0, prepare=prepare).position_counts == 0    # first SYNC: latch only
    fb = sync(d, 11, 7.0, prepare=prepare)       # one sample under 5 V, latched before 7 V acts
    assert (fb.seq, fb.position_counts) == (11, 5)
    fb = sync(d, 14, 1.0, prepare=prepare)       # 3 samples (a skipped grid) under 7 V
    assert (fb.seq, fb.position_counts) == (14, 5 + 3 * 7)
    assert plant.steps - (1 if prepare else 0) == 4


def test_prepare_only_moves_work_off_the_answer_path():
    runs = []
    for prepare in (True, False):
        d, _ = enabled()
        runs.append([sync(d, s, u, prepare=prepare).position_counts
                     for s, u in [(0, 1.0), (1, 2.0), (2, -1.0), (5, 3.0), (6, 1.0), (9, 0.0)]])
    assert runs[0] == runs[1] == [0, 1, 3, 0, 3, 6]


def test_duplicates_and_overtaken_syncs_step_nothing_and_answer_the_latch_again():
    d, plant = enabled()
    sync(d, 100, 2.0)
    sync(d, 101, 3.0)
    before = plant.steps
    fb = sync(d, 101, 9.0)                       # duplicate
    assert fb.position_counts == 2 and d.u_V == 3.0
    fb = sync(d, 100 - OVERTAKEN_WINDOW + 101 - 100, 9.0)   # within the window behind: stale
    assert fb.position_counts == 2 and plant.steps == before
    assert samples_since(101, 101) is None and samples_since(101 - OVERTAKEN_WINDOW, 101) is None


def test_a_restarted_master_far_behind_steps_one_sample():
    d, _ = enabled()
    sync(d, 1000, 1.0)
    fb = sync(d, 0, 4.0)                         # 1000 behind: a new master's first SYNC
    assert fb.seq == 0 and fb.position_counts == 1
    assert samples_since(0, 40000) == 25536 and samples_since(0, 0x8000) == 1


def test_a_long_silence_is_stepped_for_the_catch_up_bound_only():
    d, plant = enabled()
    sync(d, 0, 1.0, prepare=False)
    fb = sync(d, 2000, 0.0, prepare=False)
    assert fb.position_counts == MAX_CATCH_UP_SAMPLES


def test_lockstep_applies_the_command_for_one_sample_then_answers():
    d, plant = enabled(CW_LOCKSTEP)
    assert sync(d, 0, 5.0, CW_LOCKSTEP).position_counts == 5
    assert sync(d, 1, 2.0, CW_LOCKSTEP).position_counts == 7
    assert sync(d, 7, 1.0, CW_LOCKSTEP).position_counts == 8     # one sample whatever the seq


def test_no_voltage_reaches_the_plant_unless_operation_enabled():
    plant = Summing()
    d = CyclicDrive(plant)
    d.exchange(DriveCommand(seq=0, controlword=cia402.CW_SHUTDOWN, u_v=9.0))
    fb = d.exchange(DriveCommand(seq=1, controlword=cia402.CW_SHUTDOWN, u_v=9.0))
    assert fb.position_counts == 0 and d.last_applied_V == 0.0


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(1, 5), st.integers(-10, 10)), min_size=1, max_size=40))
def test_synchronous_position_is_the_sum_over_the_grid_of_the_command_in_force(steps):
    """Hand calculation: with SYNCs at grid g_0 < g_1 < ..., the position latched at g_i is
    the sum over j < i of u_j (g_{j+1} - g_j)."""
    d, _ = enabled()
    g, expected, prev_u = 0, 0.0, None
    sync(d, 0, 0.0)
    prev_u = 0.0
    for gap, u in steps:
        g += gap
        expected += prev_u * gap
        fb = sync(d, g & 0xFFFF, u)
        assert fb.position_counts == round(expected)
        prev_u = u
