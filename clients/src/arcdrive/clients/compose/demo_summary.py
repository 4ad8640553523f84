"""What the demo prints: the Sec. 5.2 indices of each commanded trajectory, read back from the
recorded telemetry, and the daemon's loop figures in units a person reads. Sans-IO.

Every sample a trajectory commands is in its column: a segment is a contiguous run of
TRAJECTORY_ACTIVE samples (t in [0, duration); at t = duration y_d is at rest at the end
point, and the sinusoid ramps out to it, so nothing is cut off). What follows a trajectory,
the hold until the next command, is not part of its indices; its largest error is printed
on its own row ("hold e_M"), so no error in the record goes unreported.
"""
from __future__ import annotations

import numpy as np

from arcdrive.protocol.enums import SampleFlags
from arcdrive.clients.units import duration_text
from arcdrive.clients.compose.metrics import indices

SEGMENTS = (("sine", "sinusoid"), ("p2p", "p2p"))
ROWS = (("e_M_um", "e_M (µm)"), ("e_F_um", "e_F (µm)"), ("L2e_um", "L2[e] (µm)"), ("L2u_V", "L2[u] (V)"),
        ("L2du_V", "L2[Δu] (V)"), ("c_u", "c_u"), ("e_rest_um", "e_rest (µm)"),
        ("samples", "samples"), ("duration_s", "duration (s)"), ("hold_e_M_um", "hold e_M (µm)"))


def active_runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) of each contiguous run of TRAJECTORY_ACTIVE samples."""
    active = (np.asarray(flags).astype(int) & int(SampleFlags.TRAJECTORY_ACTIVE)) != 0
    edges = np.flatnonzero(np.diff(np.r_[0, active.astype(int), 0]))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def segment_indices(data: dict, which: int) -> dict | None:
    """Indices over the ``which``-th trajectory, and the largest |e| of the hold after it."""
    runs = active_runs(data["flags"])
    if which >= len(runs):
        return None
    a, b = runs[which]
    t, y_d, e = data["t_s"][a:b], data["y_d_m"][a:b], data["e_m"][a:b]
    rest = np.r_[False, np.diff(y_d) == 0.0]
    stop = runs[which + 1][0] if which + 1 < len(runs) else len(data["t_s"])
    hold = np.abs(data["e_m"][b:stop])
    return indices(t, e, data["u_v"][a:b], rest).as_dict() | {
        # to the ns: loop times are sums of T_s, not exact in binary
        "samples": int(b - a), "duration_s": round(float(t[-1] - t[0] + (t[1] - t[0] if b - a > 1 else 0.0)), 9),
        "hold_e_M_um": float(hold.max() * 1e6) if len(hold) else None}


def _num(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, int):
        return str(value)
    if abs(value) < 1e-6:
        return "0"
    return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"


def loop_text(loop: dict, clock: str) -> str:
    timing = (f"mean period {duration_text(loop['period_s'])}, "
              f"largest period deviation {duration_text(loop['jitter_s'])}")
    if clock == "lockstep":
        timing += " (lockstep: the wall-clock pace of the twin's answers, not deadline timing)"
    return (f"loop: {loop['cycles']} cycles, {timing}, {loop['overruns']} overruns, "
            f"{loop['missed_feedback']} missed feedback")


def format_demo(result: dict) -> str:
    lines = ["run 1 (the law as configured), each trajectory in detail (Xu & Yao 2000, Sec. 5.2):",
             f"{'index':<15}" + "".join(f"{title:>10}" for _, title in SEGMENTS)]
    for key, label in ROWS:
        lines.append(f"{label:<15}" + "".join(
            f"{_num(result[seg].get(key)) if result[seg] else '-':>10}" for seg, _ in SEGMENTS))
    lines += ["(each column covers every sample its trajectory commands; the hold row is the "
              "largest error after it, until the next command)", "", loop_text(result["loop"], result["clock"])]
    rec = result["recorded"]
    lines += [f"recorded {rec['samples']} samples, {rec['gaps']} gaps; the monitor logged "
              f"{result['monitor_samples']} samples to the .rrd (every run, from its start)",
              f"telemetry: {result['telemetry_file']}", f"estimates: {result['estimates_file']}",
              f"rerun:     {result['rrd_file']}  (open with: .venv/bin/rerun {result['rrd_file']})"]
    return "\n".join(lines)
