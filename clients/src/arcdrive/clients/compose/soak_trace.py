"""Each safe stop of the soak traced to its cause, from the daemon's own recording: the soak
injects faults the daemon must ride through (lost, duplicated, reordered frames), and corrupted
frames that still decode, which FAULTS.md lets stop the axis (a wrong position in front of the
stroke and following-error guards, a wrong statusword). A stop is explained only as one of
those; anything else (a following error grown over cycles, as a cluster of the host's stalls
gives) is a finding.

The twin's frames are the only source of positions and statuswords, and it raises no drive
fault of its own; so a stop is "a corrupted position" when the recorded position jumps by more
than ``JUMP_M`` in one cycle at its onset (a physical step is at most v·T = 40 µm at the
soak's 0.1 m/s), and "a corrupted statusword" when it is a DRIVE_FAULT without such a jump.
"""
from __future__ import annotations

import numpy as np

from arcdrive.protocol.enums import SampleFlags

JUMP_M = 200e-6       # five times the largest step the soak's trajectories make in a cycle
LOOK_BACK = 2         # rows before the onset row in which the jump may lie


def onsets(y_m: np.ndarray, flags: np.ndarray) -> list[tuple[int, float]]:
    """(row, largest one-cycle |Δy| over the onset row and the ``LOOK_BACK`` before it) for
    each row where the FAULT flag rises."""
    fault = (flags.astype(np.int64) & int(SampleFlags.FAULT)) != 0
    rises = np.flatnonzero(fault & ~np.r_[False, fault[:-1]])
    dy = np.abs(np.diff(y_m, prepend=y_m[:1]))
    return [(int(i), float(dy[max(i - LOOK_BACK, 0):i + 1].max())) for i in rises]


def cause(faults: str, jump_m: float) -> str | None:
    """What FAULTS.md allows the stop to be, or None where it is none of those."""
    if jump_m > JUMP_M:
        return "a corrupted position"
    if "DRIVE_FAULT" in faults:
        return "a corrupted statusword"
    return None


def trace(recordings: list[dict[str, np.ndarray]], faults_seen: list[str]) -> list[dict]:
    """One entry per safe stop, in order: its onset in the recordings (their columns y_m,
    flags, t_s) matched with the faults the soak saw, and its cause. Stops the recordings do
    not show (or onsets beyond those seen) come out with cause None."""
    found = [(rec["t_s"][i], jump) for rec in recordings
             for i, jump in onsets(rec["y_m"], rec["flags"])]
    out = []
    for k in range(max(len(found), len(faults_seen))):
        t_s, jump = found[k] if k < len(found) else (None, 0.0)
        faults = faults_seen[k] if k < len(faults_seen) else "not seen by the soak's client"
        out.append({"t_s": None if t_s is None else round(float(t_s), 4), "faults": faults,
                    "jump_mm": round(jump * 1e3, 3),
                    "cause": cause(faults, jump) if t_s is not None and k < len(faults_seen)
                    else None})
    return out
