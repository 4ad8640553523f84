"""The real-time settings every composed run uses (demo, soak, the loop and flood benchmarks),
declared once; ``deploy/axis-x.toml`` ships the same [loop] keys (a test holds them equal).

- the loop thread pinned to CPU 1 at SCHED_FIFO 50;
- the daemon's other threads, zenoh's included, at SCHED_FIFO 10 (the client's recorder and
  rerun monitor, and whatever else runs, cannot delay an answer);
- the twin's process, zenoh's threads included, at SCHED_FIFO 20: above the daemon's other
  threads, so a drive's safety path does not wait for the controller's housekeeping. At 10, a
  stop reaching the twin during a flood of the daemon's safety key waited behind the daemon's
  threads busy with it: the drive's p90 was 1.40-1.61 times the probes', against 0.97-1.12
  at 20 (BENCHMARKS.md, bench-flood);
- a router's threads (``arcdrive router --fifo-priority``, as ``deploy/arcdrive-router.service``
  runs it) at the twin's priority: every exchange and every drive's safety input of a routed
  deployment passes through it. On SCHED_OTHER it got what CPU the real-time daemon and twins
  left, and on a 2-core host the routed X-Y deployment left commands and Status queries
  unanswered (BENCHMARKS.md, "Routed deployment");
- the last 0.1 ms before each deadline busy-waited, so the cycle starts on its deadline
  (the plain exchange only);
- the split exchange every 8th period (the drive runs the SYNCs between from its horizon);
- every CPU's wake-up latency held at 0 µs (idle CPUs poll instead of halting), by the daemon
  and by the twin, so that a frame arriving at an idle CPU is taken at once.

Each falls back with a log line where the machine does not permit it. Measured in
BENCHMARKS.md ("Real time").
"""
from __future__ import annotations

LOOP = {"cpu": 1, "fifo_priority": 50, "process_fifo_priority": 10, "spin_s": 0.0001,
        "cpu_latency_us": 0, "split_every": 8}
TWIN_ABOVE_SERVICE = 10      # the twin's SCHED_FIFO priority over the daemon's other threads
TWIN_FIFO_PRIORITY = LOOP["process_fifo_priority"] + TWIN_ABOVE_SERVICE
TWIN_CPU_LATENCY_US = LOOP["cpu_latency_us"]
ROUTER_FIFO_PRIORITY = TWIN_FIFO_PRIORITY    # the router carries the drives' link: it runs
                                             # where the drives do


def loop_toml(loop: dict | None = None) -> str:
    """The [loop] keys as TOML lines (no table header)."""
    return "".join(f"{k} = {v!r}\n" for k, v in (LOOP if loop is None else loop).items())


def router_args() -> list[str]:
    """The router's real-time arguments, as the shipped unit gives them."""
    return ["--fifo-priority", str(ROUTER_FIFO_PRIORITY)]


def node_toml() -> str:
    """The twin's [node] policy lines."""
    return f"fifo_priority = {TWIN_FIFO_PRIORITY}\ncpu_latency_us = {TWIN_CPU_LATENCY_US}\n"
