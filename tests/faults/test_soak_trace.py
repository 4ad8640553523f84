"""The soak's safe stops traced to their cause from the recording (sans-IO, hand-built rows)."""
import numpy as np
import pytest

from arcdrive.clients.compose.soak_trace import JUMP_M, cause, onsets, steps_per_cycle, trace
from arcdrive.protocol.enums import SampleFlags as F

EN, FA, ST = int(F.ENABLED), int(F.FAULT), int(F.ENABLED | F.FEEDBACK_STALE)


def rec(y_um, flags, cycle=None):
    n = len(y_um)
    cycle = np.arange(n) if cycle is None else np.array(cycle)
    return {"y_m": np.array(y_um, float) * 1e-6, "flags": np.array(flags), "cycle": cycle,
            "t_s": cycle * 4e-4}


def test_steps_are_per_cycle_since_the_last_fresh_row():
    # a skipped stretch (cycles 2 -> 21: 760 µm in 19 cycles = 40 µm a cycle), then stale rows
    # that reuse the position and a fresh one 3 cycles on (120 µm / 3), then a glitch
    r = rec([0, 40, 800, 800, 800, 920, 5000],
            [EN, EN, EN, ST, ST, EN, EN], cycle=[1, 2, 21, 22, 23, 24, 25])
    assert steps_per_cycle(r["y_m"], r["cycle"], r["flags"]) == \
        pytest.approx(np.array([0, 40, 40, 0, 0, 40, 4080]) * 1e-6, abs=1e-12)


def test_onsets_and_the_step_before_each():
    r = rec([0, 40, 80, 5000, 5000, 100, 140, 180, 220, 260],
            [EN, EN, EN, FA, FA, EN, EN, EN, EN, FA])
    found = onsets(r["y_m"], r["cycle"], r["flags"])
    assert [i for i, _ in found] == [3, 9]
    assert [s for _, s in found] == pytest.approx([4920e-6, 40e-6], abs=1e-12)


def test_the_cause_by_hand():
    assert cause("STROKE_LIMIT", 4.92e-3) == "a corrupted position"
    assert cause("TRACKING_ERROR", JUMP_M * 1.01) == "a corrupted position"
    assert cause("TRACKING_ERROR", JUMP_M) is None           # a following error grown: a finding
    assert cause("DRIVE_FAULT", 0.0) == "a corrupted statusword"


def test_stops_are_matched_in_order_across_recordings_and_unmatched_ones_are_unexplained():
    first = rec([0, 40, 9000, 9000], [EN, EN, FA, FA])
    second = rec([0, 40, 80, 120], [EN, EN, EN, FA])
    out = trace([first, second], ["STROKE_LIMIT", "TRACKING_ERROR", "DRIVE_FAULT"])
    assert out == [
        {"t_s": 0.0008, "faults": "STROKE_LIMIT", "step_um_per_cycle": 8960.0,
         "cause": "a corrupted position"},
        {"t_s": 0.0012, "faults": "TRACKING_ERROR", "step_um_per_cycle": 40.0, "cause": None},
        {"t_s": None, "faults": "DRIVE_FAULT", "step_um_per_cycle": 0.0, "cause": None}]
