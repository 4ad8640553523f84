"""The real-time settings every composed run uses (demo, soak, the loop and flood benchmarks),
declared once; ``deploy/axis-x.toml`` ships the same [loop] keys (a test holds them equal).

- the loop thread pinned to CPU 1 at SCHED_FIFO 50;
- the daemon's other threads and the twin's process, zenoh's threads included, at SCHED_FIFO
  10 (the client's recorder and rerun monitor, and whatever else runs, cannot delay an answer);
- the last 0.1 ms before each deadline busy-waited, so the cycle starts on its deadline.

Each falls back with a log line where the machine does not permit it. Measured in
BENCHMARKS.md ("Real time").
"""
from __future__ import annotations

LOOP = {"cpu": 1, "fifo_priority": 50, "process_fifo_priority": 10, "spin_s": 0.0001}
TWIN_FIFO_PRIORITY = LOOP["process_fifo_priority"]


def loop_toml(loop: dict | None = None) -> str:
    """The [loop] keys as TOML lines (no table header)."""
    return "".join(f"{k} = {v!r}\n" for k, v in (LOOP if loop is None else loop).items())


def node_toml() -> str:
    """The twin's [node] policy line."""
    return f"fifo_priority = {TWIN_FIFO_PRIORITY}\n"
