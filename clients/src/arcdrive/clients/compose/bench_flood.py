"""``python -m arcdrive.clients.compose.bench_flood [TRIALS]``: issue 10's flood figures.

Daemon (axes x, y, real time, loop thread SCHED_FIFO where permitted) and two twins as
processes on loopback; a flooder process (one operator session) puts ResetEstimates on
``x/cmd/control`` as fast as it can. Measured, each without and with the flood:
- y's loop rate (Status cycles over loop time) and missed feedback,
- TRIALS emergency stops on y from another session: cycles from the instant before the
  client's call to the deadline of the cycle whose command carried the stop (the accepted
  event's t_s against the loop's t = 0, which the daemon's "ready" line gives on this host's
  monotonic clock), how many within 2 cycles, and the wall time until the answer came back,
- whether either axis raised FEEDBACK_WATCHDOG.
The watchdog is set to 4 s (and the following-error window to 20 mm) so the figures run to
the end on a shared host; the deployed 50 ms watchdog would trip on the twins' starvation.
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.clients.compose import realtime_settings
from arcdrive.clients.compose.demo import free_port
from arcdrive.clients.compose.processes import ManagedProcess
from arcdrive.protocol.enums import EventKind

PERIOD_S = 0.0004
FLOODER = """
import sys, time
from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.protocol import codec, keys, messages as m
with DriveClient("x", ZenohOptions.resolve([sys.argv[1]], env={})) as c:
    c.status()
    o = m.Origin(c.daemon_id, c.session_id)
    pub = c.session.declare_publisher(keys.key_cmd_control("x"))
    payloads = [codec.encode(m.ResetEstimates(o), s) for s in range(1, 4097)]
    t0, n = time.monotonic(), 0
    while time.monotonic() - t0 < float(sys.argv[2]):
        pub.put(payloads[n & 4095]); n += 1
    print(n, flush=True)
"""


def _configs(work: Path, ep: str) -> tuple[Path, list[Path]]:
    body = ('[loop]\nclock = "realtime"\n' + realtime_settings.loop_toml() + '[zenoh]\nmode = "peer"\n'
            f'listen = ["{ep}"]\n')
    for a in ("x", "y"):
        body += (f'[axes.{a}]\nlaw = "DCARC1"\n[axes.{a}.drive]\nbackend = "zenoh"\n'
                 f'[axes.{a}.safety]\nwatchdog_s = 4.0\ntracking_error_max_m = 0.02\n')
    (work / "xy.toml").write_text(body)
    twins = []
    for a in ("x", "y"):
        t = work / f"twin-{a}.toml"
        t.write_text(f'[node]\naxis = "{a}"\ntransport = "zenoh"\n'
                     f'[node.zenoh]\nmode = "peer"\nconnect = ["{ep}"]\n')
        twins.append(t)
    return work / "xy.toml", twins


def loop_origin_s(serve_log: Path) -> float:
    """The daemon's loop t = 0 on this host's monotonic clock (one clock for every process
    here), from its "ready" line: cycle n's deadline is t0 + n T, and an Event's t_s is n T."""
    for line in serve_log.read_text().splitlines():
        if '"msg": "ready"' in line:
            return float(json.loads(line)["loop_t0_monotonic_s"])
    raise RuntimeError(f"no ready line in {serve_log}")


def _estop_trials(y: DriveClient, trials: int, t0_s: float) -> tuple[list[float], list[float]]:
    """Per E-stop: cycles from the instant before the client's call to the deadline of the
    cycle whose command carried it (the accepted event's t_s), and wall seconds until its
    answer came back."""
    cycles, answered = [], []
    for _ in range(trials):
        y.clear_fault()
        y.enable()
        time.sleep(0.02)
        t_put = time.monotonic()
        ev = y.emergency_stop()
        answered.append(time.monotonic() - t_put)
        assert ev.kind is EventKind.COMMAND_ACCEPTED
        cycles.append((t0_s + ev.t_s - t_put) / PERIOD_S)
    return cycles, answered


def _phase(x: DriveClient, y: DriveClient, trials: int, flood_s: float | None, ep: str,
           t0_s: float) -> dict:
    flooder = None
    if flood_s:
        flooder = subprocess.Popen([sys.executable, "-c", FLOODER, ep, str(flood_s)],
                                   stdout=subprocess.PIPE, text=True, start_new_session=True)
        time.sleep(1.5)
    try:
        s0, t0 = y.status(), time.monotonic()
        cycles, answered = _estop_trials(y, trials, t0_s)
        s1 = y.status()
        sent = int(flooder.communicate(timeout=flood_s + 60)[0]) if flooder else 0
    finally:
        if flooder is not None and flooder.poll() is None:
            flooder.kill()
            flooder.wait(10)
    cyc, ans = sorted(cycles), sorted(answered)

    def pct(v: list[float], q: float) -> float:
        return round(v[min(len(v) - 1, int(len(v) * q))], 2)
    wd = [c for c in (x, y) if c.status().faults & 1]
    return {"flood_per_s": round(sent / flood_s) if flood_s else 0,
            "y_rate_hz": round((s1.stats.cycles - s0.stats.cycles) / (s1.t_s - s0.t_s), 1),
            "y_overruns": s1.stats.overruns - s0.stats.overruns,
            "y_missed_feedback": s1.stats.missed_feedback - s0.stats.missed_feedback,
            "wall_s": round(time.monotonic() - t0, 1),
            "estop_cycles_p50": pct(cyc, 0.5), "estop_cycles_p90": pct(cyc, 0.9),
            "estop_cycles_p99": pct(cyc, 0.99), "estop_cycles_max": round(cyc[-1], 2),
            "estop_within_2_cycles": sum(c <= 2.0 for c in cyc),
            "trials": trials,
            "estop_answer_ms_p50": round(ans[len(ans) // 2] * 1e3, 2),
            "estop_answer_ms_max": round(ans[-1] * 1e3, 2),
            "feedback_watchdog_axes": len(wd)}


def main(argv: list[str] | None = None) -> int:
    trials = int((argv or sys.argv[1:] or ["100"])[0])
    ep = f"tcp/127.0.0.1:{free_port()}"   # a fixed port collides with another run
    with tempfile.TemporaryDirectory(prefix="arcdrive-flood-") as tmp:
        work = Path(tmp)
        daemon, twins = _configs(work, ep)
        with ManagedProcess(["serve", "--config", str(daemon)], work / "serve.log", '"msg": "ready"'), \
                ManagedProcess(["twin", "--config", str(twins[0])], work / "tx.log", "twin x ready"), \
                ManagedProcess(["twin", "--config", str(twins[1])], work / "ty.log", "twin y ready"):
            t0_s = loop_origin_s(work / "serve.log")
            opts = ZenohOptions.resolve([ep], env={})
            with DriveClient("x", opts) as x, DriveClient("y", opts) as y:
                x.status()
                x.enable()
                quiet = _phase(x, y, trials, None, ep, t0_s)
                x.clear_fault()
                x.enable()
                flood = _phase(x, y, trials, 3.0 + trials * 0.15, ep, t0_s)
                counts = {e.key: e.value for e in x.config().entries}
    print(json.dumps({"quiet": quiet, "flood": flood,
                      "x_intake_flood_dropped": counts.get("count.intake_flood_dropped"),
                      "x_intake_received": counts.get("count.intake_received")}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
