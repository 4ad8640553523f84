"""Optional real-time settings for a thread and the threads it starts: CPU pinning,
SCHED_FIFO, timer slack (each falls back with a log line when the machine does not permit
it); keeping a process's threads off a CPU (``keep_off_cpus``); the machine's CPU wake-up latency (``CpuLatencyHold``); and the process's
garbage-collection policy (``quiet_gc``).
Shared by the daemon (its loop thread, and the process before zenoh starts its threads) and
the twin (its process), so it lives here, below both; it touches no wire format."""
from __future__ import annotations

import contextlib
import ctypes
import gc
import logging
import os
import struct

log = logging.getLogger("arcdrive.realtime")
_PR_SET_TIMERSLACK = 29


def apply(cpu: int | None, fifo_priority: int | None) -> dict[str, bool]:
    """Call from the thread itself (affinity and policy are per thread on Linux; threads it
    starts afterwards inherit both, which is how zenoh's threads get them)."""
    done = {"pinned": False, "fifo": False, "timerslack": False}
    if cpu is not None:
        try:
            os.sched_setaffinity(0, {cpu})
            done["pinned"] = True
        except (OSError, ValueError) as err:
            log.warning("cpu pinning to %s refused (%s); running unpinned", cpu, err)
    if fifo_priority is not None:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(fifo_priority))
            done["fifo"] = True
        except (OSError, AttributeError) as err:
            log.warning("SCHED_FIFO priority %s refused (%s); staying on SCHED_OTHER",
                        fifo_priority, err)
    try:  # 1 ns slack: sleeps end at the requested time instead of up to 50 µs later
        libc = ctypes.CDLL(None, use_errno=True)
        done["timerslack"] = libc.prctl(_PR_SET_TIMERSLACK, 1, 0, 0, 0) == 0
    except (OSError, AttributeError):
        pass
    return done


def keep_off_cpus(cpus: set[int], task_dir: str = "/proc/self/task") -> set[int] | None:
    """Move every thread of this process (and so the threads they start later) off ``cpus``,
    onto the other CPUs it may use: for a process of clients beside a loop pinned to one of
    ``cpus``. Returns the CPUs now used; None, with a log line, where no CPU would remain or
    the machine refuses (nothing changed then). ``kept_off_cpus`` undoes it on exit."""
    rest = os.sched_getaffinity(0) - set(cpus)
    if not rest:
        log.warning("keeping off CPUs %s would leave none; threads stay where they are",
                    sorted(cpus))
        return None
    try:
        _pin_threads(rest, task_dir)
    except OSError as err:
        log.warning("moving threads off CPUs %s refused (%s); they stay", sorted(cpus), err)
        return None
    return rest


@contextlib.contextmanager
def kept_off_cpus(cpus: set[int]):
    """``keep_off_cpus`` for the block; afterwards every thread may use the CPUs it had."""
    before = os.sched_getaffinity(0)
    used = keep_off_cpus(cpus)
    try:
        yield used
    finally:
        if used is not None:
            _pin_threads(before, "/proc/self/task")


def _pin_threads(cpus: set[int], task_dir: str) -> None:
    for tid in sorted(int(t) for t in os.listdir(task_dir)):
        try:
            os.sched_setaffinity(tid, cpus)
        except ProcessLookupError:      # the thread ended meanwhile
            pass


# ---- the CPUs' wake-up latency --------------------------------------------------------------
# An idle CPU halts; waking it for an arriving frame costs tens to hundreds of µs (a virtual
# CPU's halt is a trip through the hypervisor). The kernel's PM QoS limit, written to
# /dev/cpu_dma_latency and held while the file stays open, keeps every CPU in idle states
# that wake within it (0: polling idle). Measured here (BENCHMARKS.md, "Timed loop"): the
# daemon-twin round trip fell from 343 to 219 µs p50 on a quiet machine.
CPU_LATENCY_DEVICE = "/dev/cpu_dma_latency"


class CpuLatencyHold:
    """Hold the machine's CPU wake-up latency at ``max_us`` until ``close`` (PM QoS, the
    kernel's documented interface: a native 32-bit integer written to the device; the limit
    lasts while the file is open, so a crashed process releases it too). Where the device is
    missing or not writable: a log line, ``held`` stays False, nothing else changes."""

    def __init__(self, max_us: int, device: str = CPU_LATENCY_DEVICE) -> None:
        self.max_us, self.device = max_us, device
        self._fd: int | None = None
        try:
            fd = os.open(device, os.O_WRONLY)
        except OSError as err:
            log.warning("CPU latency limit of %d µs not set (%s: %s); idle CPUs may wake "
                        "slowly", max_us, device, err.strerror)
            return
        try:
            os.write(fd, struct.pack("=i", max_us))
        except OSError as err:
            os.close(fd)
            log.warning("CPU latency limit of %d µs refused by %s (%s)", max_us, device,
                        err.strerror)
            return
        self._fd = fd

    @property
    def held(self) -> bool:
        return self._fd is not None

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> "CpuLatencyHold":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def hold_cpu_latency(max_us: int | None) -> CpuLatencyHold | None:
    """A hold at ``max_us``, or None when no limit is configured."""
    return None if max_us is None else CpuLatencyHold(max_us)


# ---- the garbage collector ------------------------------------------------------------------
# A full (generation 2) collection scans every tracked object and holds the GIL while it does:
# with a heap of a few hundred thousand objects that is tens of ms, and every thread waits,
# the loop's included (a 35 ms stall was seen with 60 s of telemetry kept in memory, the
# command held all that time). Young generations are scanned as usual (well under 1 ms).
FULL_COLLECTIONS_NEVER = 2**31 - 1


def quiet_gc() -> tuple[int, int, int]:
    """Call once the process is set up: everything alive now is frozen out of every future
    scan, and no full collection runs by itself; ``collect_full`` runs one where a stall is
    harmless (the daemon: while every axis is disabled). Young collections stay automatic.
    Returns the thresholds before, for ``normal_gc`` (a daemon or twin run inside a longer
    process, a test or the demo, gives the collector back when it closes)."""
    before = gc.get_threshold()
    gc.freeze()
    gc.set_threshold(before[0], before[1], FULL_COLLECTIONS_NEVER)
    return before


def normal_gc(thresholds: tuple[int, int, int]) -> None:
    gc.unfreeze()
    gc.set_threshold(*thresholds)


def collect_full() -> int:
    """One full collection now (the caller chose a moment when a stall is harmless)."""
    return gc.collect()
