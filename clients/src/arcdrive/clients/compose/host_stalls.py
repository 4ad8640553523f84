"""What the machine itself allows: how often, and for how long, a thread of the highest
real-time priority does not run although it is due. One such thread per CPU, pinned, at
SCHED_FIFO 90 (above everything of arcdrive's), sleeps 200 µs at a time; a wake-up later
than ``STALL_S`` is a stall of that CPU. On a virtual machine these are mostly the host
running something else on the physical CPU (the guest cannot tell, and no setting of ours
removes them); while the daemon's CPU stalls, the drive holds the last command.

    measure(10.0) -> {"0": {"stalls_per_s": .., "p50_ms": .., "max_ms": ..}, "1": {..}}

Beside a run (a test, a soak), as its own process so that no other thread's GIL delays it:

    python -m arcdrive.clients.compose.host_stalls 300   # one line per stall: cpu t_s ms
"""
from __future__ import annotations

import os
import sys
import threading
import time
from typing import Callable

STALL_S = 0.002            # a wake-up this late is a stall (five cycles of the 0.4 ms loop)
NAP_S = 200e-6
WATCH_NAP_S = 1e-3         # beside a run: 1,000 wake-ups a second per CPU, not 5,000
PROBE_FIFO_PRIORITY = 90


def probe(duration_s: float, now: Callable[[], float] = time.monotonic,
          nap: Callable[[float], None] = time.sleep,
          seen: Callable[[float, float], None] = lambda t, gap: None) -> list[float]:
    """The lengths (s) of the gaps between consecutive wake-ups longer than ``STALL_S``; each
    is also given to ``seen(t_s, gap_s)`` as it ends (``t_s`` on ``now``'s clock)."""
    stalls, last = [], now()
    end = last + duration_s
    while last < end:
        nap(NAP_S)
        t = now()
        if t - last > STALL_S:
            stalls.append(t - last)
            seen(t, t - last)
        last = t
    return stalls


def _on_cpu(cpu: int) -> bool:
    """Pin the calling thread to ``cpu`` at SCHED_FIFO ``PROBE_FIFO_PRIORITY``; False where
    SCHED_FIFO is refused (the probe then runs at normal priority)."""
    os.sched_setaffinity(0, {cpu})
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(PROBE_FIFO_PRIORITY))
        return True
    except (OSError, AttributeError):
        return False


def summary(stalls_s: list[float], duration_s: float) -> dict:
    """Rate and lengths of one CPU's stalls (ms)."""
    ms = sorted(s * 1e3 for s in stalls_s)
    pick = (lambda q: round(ms[min(len(ms) - 1, int(q * len(ms)))], 2)) if ms else (lambda q: 0.0)
    return {"stalls": len(ms), "stalls_per_s": round(len(ms) / duration_s, 2),
            "p50_ms": pick(0.5), "max_ms": round(ms[-1], 2) if ms else 0.0,
            "stalled_fraction": round(sum(ms) / 1e3 / duration_s, 5)}


def measure(duration_s: float) -> dict:
    """Every usable CPU probed at once for ``duration_s``; where SCHED_FIFO is refused the
    probe runs at normal priority and says so (``fifo``: false)."""
    found: dict[str, dict] = {}

    def run(cpu: int) -> None:
        fifo = _on_cpu(cpu)
        found[str(cpu)] = summary(probe(duration_s), duration_s) | {"fifo": fifo}

    _each_cpu(run)
    return found


def _each_cpu(run: Callable[[int], None]) -> None:
    threads = [threading.Thread(target=run, args=(c,), name=f"stall-probe-{c}")
               for c in sorted(os.sched_getaffinity(0))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def watch(duration_s: float, out=sys.stdout) -> None:
    """Every CPU probed for ``duration_s``, napping ``WATCH_NAP_S``; each gap over ``STALL_S``
    printed as it ends, ``cpu t_s ms`` (t_s on CLOCK_MONOTONIC, which every process of the
    machine shares; a gap includes the nap)."""
    lock = threading.Lock()

    def run(cpu: int) -> None:
        def seen(t_s: float, gap_s: float) -> None:
            with lock:
                print(f"{cpu} {t_s:.6f} {gap_s * 1e3:.3f}", file=out, flush=True)
        fifo = _on_cpu(cpu)
        with lock:
            print(f"# cpu {cpu} fifo {fifo}", file=out, flush=True)
        probe(duration_s, nap=lambda _: time.sleep(WATCH_NAP_S), seen=seen)

    _each_cpu(run)


if __name__ == "__main__":
    watch(float(sys.argv[1]) if len(sys.argv) > 1 else 600.0)
