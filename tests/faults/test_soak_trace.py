"""The soak's safe stops traced to their cause from the recording (sans-IO, hand-built rows)."""
import numpy as np
import pytest

from arcdrive.clients.compose.soak_trace import JUMP_M, cause, onsets, trace
from arcdrive.protocol.enums import SampleFlags as F

EN, FA = int(F.ENABLED), int(F.FAULT)


def rec(y_um, flags):
    return {"y_m": np.array(y_um, float) * 1e-6, "flags": np.array(flags),
            "t_s": np.arange(len(y_um)) * 4e-4}


def test_onsets_and_the_jump_before_each():
    r = rec([0, 40, 80, 5000, 5000, 100, 140, 180, 220, 260],
            [EN, EN, EN, FA, FA, EN, EN, EN, EN, FA])
    found = onsets(r["y_m"], r["flags"])
    assert [i for i, _ in found] == [3, 9]
    assert [jump for _, jump in found] == pytest.approx([4920e-6, 40e-6], abs=1e-12)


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
        {"t_s": 0.0008, "faults": "STROKE_LIMIT", "jump_mm": 8.96, "cause": "a corrupted position"},
        {"t_s": 0.0012, "faults": "TRACKING_ERROR", "jump_mm": 0.04, "cause": None},
        {"t_s": None, "faults": "DRIVE_FAULT", "jump_mm": 0.0, "cause": None}]
