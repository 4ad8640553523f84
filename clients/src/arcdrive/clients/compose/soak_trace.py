"""Each safe stop of the soak traced to its cause, from the daemon's own recording: the soak
injects faults the daemon must ride through (lost, duplicated, reordered frames), and corrupted
frames that still decode, which FAULTS.md lets stop the axis (a wrong position in front of the
stroke and following-error guards, a wrong statusword). A stop is explained only as one of
those; anything else (a following error grown over cycles, as a cluster of the host's stalls
gives) is a finding.

The twin's frames are the only source of positions and statuswords, and it raises no drive
fault of its own; so a stop is "a corrupted position" when, at its onset, the recorded position
moved faster than ``JUMP_M`` per cycle since the previous fresh measurement (a physical step is
at most v·T = 40 µm at the soak's 0.1 m/s; a stall of either process spreads its travel over
the cycles it lasted: skipped rows, or rows that reused the last position), and "a corrupted
statusword" when it is a DRIVE_FAULT without such a step. A corrupted position far below the
following-error window can still cause the stop, through the law's velocity difference.
"""
from __future__ import annotations

import numpy as np

from arcdrive.protocol.enums import SampleFlags

JUMP_M = 100e-6       # per cycle: 2.5 times the largest step the soak's trajectories make
LOOK_BACK = 2         # rows before the onset row in which the step may lie


def steps_per_cycle(y_m: np.ndarray, cycle: np.ndarray, flags: np.ndarray) -> np.ndarray:
    """|Δy| of each row from the previous fresh row (one not flagged FEEDBACK_STALE), divided
    by the cycles between them; 0 for the first row."""
    fresh = (flags.astype(np.int64) & int(SampleFlags.FEEDBACK_STALE)) == 0
    out = np.zeros(len(y_m))
    last = None
    for i in range(len(y_m)):
        if last is not None and cycle[i] > cycle[last]:
            out[i] = abs(y_m[i] - y_m[last]) / (cycle[i] - cycle[last])
        if fresh[i]:
            last = i
    return out


def onsets(y_m: np.ndarray, cycle: np.ndarray, flags: np.ndarray) -> list[tuple[int, float]]:
    """(row, the largest step per cycle over the onset row and the ``LOOK_BACK`` before it)
    for each row where the FAULT flag rises."""
    fault = (flags.astype(np.int64) & int(SampleFlags.FAULT)) != 0
    rises = np.flatnonzero(fault & ~np.r_[False, fault[:-1]])
    step = steps_per_cycle(y_m, cycle, flags)
    return [(int(i), float(step[max(i - LOOK_BACK, 0):i + 1].max())) for i in rises]


def cause(faults: str, jump_m: float) -> str | None:
    """What FAULTS.md allows the stop to be, or None where it is none of those."""
    if jump_m > JUMP_M:
        return "a corrupted position"
    if "DRIVE_FAULT" in faults:
        return "a corrupted statusword"
    return None


def trace(recordings: list[dict[str, np.ndarray]], faults_seen: list[str]) -> list[dict]:
    """One entry per safe stop, in order: its onset in the recordings (their columns y_m,
    cycle, flags, t_s) matched with the faults the soak saw, and its cause. Stops the recordings do
    not show (or onsets beyond those seen) come out with cause None."""
    found = [(rec["t_s"][i], jump) for rec in recordings
             for i, jump in onsets(rec["y_m"], rec["cycle"], rec["flags"])]
    out = []
    for k in range(max(len(found), len(faults_seen))):
        t_s, jump = found[k] if k < len(found) else (None, 0.0)
        faults = faults_seen[k] if k < len(faults_seen) else "not seen by the soak's client"
        out.append({"t_s": None if t_s is None else round(float(t_s), 4), "faults": faults,
                    "step_um_per_cycle": round(jump * 1e6, 1),
                    "cause": cause(faults, jump) if t_s is not None and k < len(faults_seen)
                    else None})
    return out
