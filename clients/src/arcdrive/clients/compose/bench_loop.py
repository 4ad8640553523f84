"""Loop benchmark: the real-time loop at 2.5 kHz against a twin in another process, and the
lockstep cycle rate, over zenoh (loopback) or CAN (udp_multicast inside a private network
namespace, never on the host's interfaces).

    run(60.0, "zenoh") -> {"realtime": {...rate, jitter, overruns...}, "lockstep": {...}}

The twin is started as ``arcdrive twin`` in a subprocess (this module never imports the twin),
the axis is enabled and follows the paper's sinusoid for the whole run, so the law is loaded.
Beside the loop figures: the CPU the daemon's process (this one) and the twin's used over the
measured window, in cores (1.0 = one core busy the whole time), and over zenoh the answers'
latency from each command's send to its answer's arrival (p50, p99, max, and the fraction
later than one period, comparable with the sync prototype's missed fraction).
``python -m arcdrive.clients.compose.bench_loop DURATION TRANSPORT`` prints the dict as JSON.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.errors import TransportError
from arcdrive.runtime.tomlfile import read_toml
from arcdrive.service.config import load_config
from arcdrive.service.daemon.app import Daemon
from arcdrive.service.streaming.publisher import MemorySink
from arcdrive.clients.compose import host_stalls, realtime_settings

ZENOH_PORT = 17490
CAN_PORT = 43190
GROUP = "239.74.163.2"
NETNS_SETUP = ("ip link set lo up && ip link set lo multicast on && "
               "ip route add 224.0.0.0/4 dev lo && exec \"$0\" \"$@\"")


def _twin(tmp: Path, transport: str, loop: dict) -> subprocess.Popen:
    """``arcdrive twin`` in its own session, with the daemon's process policy: its
    ``process_fifo_priority`` + ``TWIN_ABOVE_SERVICE`` as the twin's SCHED_FIFO priority (as
    ``realtime_settings`` and the shipped twin configs), and its ``cpu_latency_us``."""
    twin = {"fifo_priority": None if loop.get("process_fifo_priority") is None else
            loop["process_fifo_priority"] + realtime_settings.TWIN_ABOVE_SERVICE,
            "cpu_latency_us": loop.get("cpu_latency_us")}
    policy = "".join(f"{key} = {v}\n" for key, v in twin.items() if v is not None)
    node = (f'[node]\naxis = "x"\ntransport = "zenoh"\n{policy}'
            f'[node.zenoh]\nconnect = ["tcp/127.0.0.1:{ZENOH_PORT}"]\n') if transport == "zenoh" \
        else (f'[node]\naxis = "x"\ntransport = "can"\n{policy}[node.can]\ninterface = "udp_multicast"\n'
              f'channel = "{GROUP}"\nport = {CAN_PORT}\n')
    (tmp / "twin.toml").write_text(node)
    p = subprocess.Popen([sys.executable, "-m", "arcdrive.clients.cli", "twin", "--config",
                          str(tmp / "twin.toml")], stderr=subprocess.PIPE, start_new_session=True)
    line = p.stderr.readline().decode()
    if "ready" not in line:
        os.killpg(p.pid, signal.SIGKILL)
        raise TransportError(f"the twin did not start: {line}")
    return p


def _cpu_s(pid: int | None = None) -> float:
    """User + system CPU time of a process so far (this one: None), from /proc (Linux)."""
    if pid is None:
        t = os.times()
        return t.user + t.system
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class _Mass:
    """The baseline's plant: a frictionless mass, one Euler step per command (no transport)."""

    def __init__(self) -> None:
        self.x = self.v = 0.0

    def step(self, u_V: float) -> float:
        self.v += 0.4e-3 * u_V / 0.06
        self.x += 0.4e-3 * self.v
        return round(self.x * 1e6) * 1e-6


STALL_S, STALL_EVERY_S = 0.010, 1.0   # the stalled variant: SIGSTOP of the daemon's process

STALLER = """
import os, signal, sys, time
pid, pause, every, count = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
for _ in range(count):
    time.sleep(every)
    t0 = time.monotonic()
    os.kill(pid, signal.SIGSTOP)
    try:
        time.sleep(pause)
    finally:
        os.kill(pid, signal.SIGCONT)
    print(round((time.monotonic() - t0) * 1e3, 2), flush=True)
"""


def _staller(pid: int, duration_s: float) -> subprocess.Popen:
    """A process of its own that stops ``pid`` for STALL_S every STALL_EVERY_S, bounded in
    count by ``duration_s``, printing each stop's measured length in ms."""
    count = max(int(duration_s / STALL_EVERY_S) - 1, 1)
    return subprocess.Popen([sys.executable, "-c", STALLER, str(pid), str(STALL_S),
                             str(STALL_EVERY_S), str(count)], stdout=subprocess.PIPE, text=True,
                            start_new_session=True)


def _measure(transport: str, clock: str, duration_s: float, loop: dict,
             stall: bool = False) -> dict:
    drive = {"backend": transport} if transport in ("zenoh", "inprocess") else {
        "backend": "can", "interface": "udp_multicast", "channel": GROUP, "port": CAN_PORT}
    cfg = load_config({"loop": {**loop, "clock": clock},
                       "zenoh": {"listen": [f"tcp/127.0.0.1:{ZENOH_PORT}"]},
                       "stream": {"queue_size": 100_000},
                       "axes": {"x": {"drive": drive, "safety": {"watchdog_s": 10.0,
                                                                  "tracking_error_max_m": 1.0}}}})
    sink = MemorySink()
    with tempfile.TemporaryDirectory() as tmp:
        inprocess = transport == "inprocess"
        d = Daemon(cfg, plants={"x": _Mass()} if inprocess else None, sinks=[sink]).start()
        twin = staller = None
        try:
            twin = None if inprocess else _twin(Path(tmp), transport, loop)
            d.submit("x", m.Enable())
            d.submit("x", m.Sinusoid(0.05, 4.0, 0.0, duration_s + 10.0))
            time.sleep(0.5)                                    # connect, enable, settle
            d.loop.stats.reset()                               # measure the steady state only
            latency = d.loop.axes[0].link.answer_latency
            if latency is not None:
                latency.reset()
            n0 = d.loop.n
            link = d.loop.axes[0].link
            frames0 = getattr(link, "frames_sent", 0)
            cpu0 = (_cpu_s(), None if twin is None else _cpu_s(twin.pid), time.monotonic())
            staller = _staller(os.getpid(), duration_s) if stall else None
            time.sleep(duration_s)
            stalls_ms = [] if staller is None else \
                [float(x) for x in staller.communicate(timeout=30)[0].split()]
            report, missed, n = d.loop.stats.report(), d.loop.stats.missed_feedback, d.loop.n - n0
            wall_s = time.monotonic() - cpu0[2]
            cpu = {"cpu_daemon_cores": round((_cpu_s() - cpu0[0]) / wall_s, 3)}
            if hasattr(link, "frames_sent"):       # CAN: the daemon's share of the bus
                cpu["daemon_frames_per_s"] = round((link.frames_sent - frames0) / wall_s)
            if twin is not None:
                cpu["cpu_twin_cores"] = round((_cpu_s(twin.pid) - cpu0[1]) / wall_s, 3)
        finally:
            if staller is not None and staller.poll() is None:
                staller.wait(duration_s + 30)   # never ended early: it could leave us stopped
            d.stop()
            if twin is not None:
                os.killpg(twin.pid, signal.SIGTERM)
                twin.wait(10)
    core = d.core("x")
    out = {"cycles": report.cycles, "rate_hz": round(report.rate_hz, 1),
           "missed_feedback_fraction": round(missed / max(report.cycles, 1), 5),
           "faults": int(core.faults), **cpu,
           # the split exchange (loop/split.py): every drive sample reached the daemon?
           "split": core.split_ok and clock == "realtime",
           "samples_lost": core.lost_samples, "horizon_underruns": core.own_stop_samples,
           "restarted_trajectories": core.restarted_segments, "held_low": core.held_low}
    if stall:
        out["daemon_stopped_ms"] = stalls_ms
    rows = [x for t in sink.of("telemetry") for x in t.samples if x.cycle >= n0
            and x.flags & SampleFlags.TRAJECTORY_ACTIVE and not x.flags & SampleFlags.FEEDBACK_STALE]
    if rows and not inprocess:          # the in-process baseline's plant is a bare mass
        e = np.array([x.e_m for x in rows])
        out.update(L2e_um=round(float(np.sqrt(np.mean(e ** 2))) * 1e6, 3),
                   e_M_um=round(float(np.max(np.abs(e))) * 1e6, 2))
    every = cfg.loop.split_every if out["split"] else 1
    out["exchange_period_us"] = round(every * cfg.loop.period_s * 1e6, 1)
    if latency is not None and latency.count:
        # from the command's send to its answer's arrival; later than the exchange's period =
        # in after the next deadline, the sync prototype's "missed"
        out.update(answer_latency_p50_us=round(latency.percentile_s(0.50) * 1e6, 1),
                   answer_latency_p99_us=round(latency.percentile_s(0.99) * 1e6, 1),
                   answer_latency_max_us=round(latency.max_s * 1e6, 1),
                   answers_later_than_period=round(
                       latency.later_than(every * cfg.loop.period_s), 5))
    if clock == "realtime":
        out.update(jitter_p50_us=round(report.jitter_p50_s * 1e6, 1),
                   jitter_p99_us=round(report.jitter_p99_s * 1e6, 1),
                   jitter_max_us=round(report.jitter_max_s * 1e6, 1),
                   overrun_fraction=round(report.overrun_fraction, 5), skipped=report.skipped)
    else:
        out["rate_hz"] = round(n / duration_s, 1)
    return out


def _in_netns(duration_s: float, loop: dict) -> dict:
    if shutil.which("unshare") is None:
        raise TransportError("the CAN benchmark needs unshare -n (udp_multicast stays off the "
                             "host's interfaces); unshare is not installed")
    r = subprocess.run(["unshare", "-n", "sh", "-c", NETNS_SETUP, sys.executable, "-m",
                        "arcdrive.clients.compose.bench_loop", str(duration_s), "can-inside",
                        "--loop-json", json.dumps(loop)],
                       capture_output=True, timeout=4 * duration_s + 120)
    if r.returncode != 0:
        raise TransportError(f"CAN benchmark in a private namespace failed: {r.stderr.decode()[-800:]}")
    return json.loads(r.stdout.decode().strip().splitlines()[-1])


def loop_settings(config_path: str | None) -> dict:
    """The [loop] table of a daemon config (its clock aside: the benchmark runs both)."""
    if config_path is None:
        return dict(realtime_settings.LOOP)
    table = dict(read_toml(config_path, "daemon config").get("loop", {}))
    table.pop("clock", None)
    return table


def run(duration_s: float, transport: str, loop: dict | None = None) -> dict:
    """Real-time loop statistics over ``duration_s`` (and ≤ 20 s without the CPU latency
    hold, beside it) and the lockstep cycle rate (≤ 10 s),
    with the loop settings ``loop`` (a daemon config's [loop] table: pinning, SCHED_FIFO,
    spin; each falls back with a log line where not permitted)."""
    loop = dict(realtime_settings.LOOP) if loop is None else loop
    if transport == "can":
        return _in_netns(duration_s, loop)
    kind = "can" if transport == "can-inside" else "zenoh"
    if kind == "zenoh" and transport != "zenoh":
        raise ValueError(f"transport = {transport!r}; accepted: 'zenoh', 'can'")
    return {"transport": "udp_multicast (private netns)" if kind == "can" else "zenoh (loopback)",
            "cycle": "synchronous: each command is SYNC n, the twin answers each (protocol.can.cyclic); "
                     "over zenoh split: the command carries a 100 ms horizon, the twin closes u_s "
                     "and runs the SYNCs between commands (loop.split_every)",
            "loop": loop,
            # the machine alone first: its CPUs' own stalls, which bound e_M (host_stalls.py)
            "host_stalls": host_stalls.measure(min(duration_s, 10.0)),
            # the same loop and law with an in-process plant: what the machine allows at all
            "baseline_inprocess": _measure("inprocess", "realtime", min(duration_s, 20.0), loop),
            "realtime": _measure(kind, "realtime", duration_s, loop),
            # the same, with the CPUs free to halt when idle (no cpu_latency_us): what the
            # PM QoS hold buys (runtime/realtime.py, CpuLatencyHold)
            "realtime_cpus_may_halt": _measure(kind, "realtime", min(duration_s, 20.0),
                                               {k: v for k, v in loop.items()
                                                if k != "cpu_latency_us"}),
            # the daemon's process stopped (SIGSTOP) for 10 ms every second: what the split
            # rides through, beside the run without stalls above
            "realtime_daemon_stopped_10ms_every_1s": _measure(kind, "realtime",
                                                              min(duration_s, 20.0), loop, True),
            "lockstep": _measure(kind, "lockstep", min(duration_s, 10.0), loop)}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m arcdrive.clients.compose.bench_loop",
                                 description="the real-time loop at 2.5 kHz against a twin")
    ap.add_argument("duration_s", type=float)
    ap.add_argument("transport", choices=("zenoh", "can", "can-inside"))
    ap.add_argument("--config", help="a daemon config whose [loop] table to measure "
                    "(default: the shipped deploy/axis-x.toml's settings)")
    ap.add_argument("--loop-json", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    loop = json.loads(a.loop_json) if a.loop_json else loop_settings(a.config)
    print(json.dumps(run(a.duration_s, a.transport, loop)))


if __name__ == "__main__":
    main()
