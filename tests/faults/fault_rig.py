"""Rigs of the fault tests: an in-process lockstep loop behind a FaultyLink (sans network, fast,
deterministic), and the pieces of the networked rigs (processes, a raw zenoh client)."""
from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import secrets
import sys
import threading
import time
import tomllib
from pathlib import Path

import zenoh
from zenoh_peer import zconf

from arcdrive.protocol import codec, keys
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import EventKind, QueryTopic
from arcdrive.service.config import load_config
from arcdrive.service.daemon.intake import Intake
from arcdrive.service.drive.faults import FaultPlan, FaultyLink
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.clock import MonotonicClock
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.streaming.outbox import Outbox

PY = sys.executable
T = 0.4e-3
DEPLOY = Path(__file__).resolve().parents[2] / "deploy"
# the real-time keys of the shipped configs; the rest of each file (ports, clock, axes) is the rig's
LOOP_REALTIME = ("cpu", "fifo_priority", "process_fifo_priority", "spin_s",
                 "gil_switch_s", "cpu_latency_us")
NODE_REALTIME = ("fifo_priority", "cpu_latency_us")


def _toml_lines(table: dict, names: tuple[str, ...]) -> str:
    return "".join(f"{k} = {json.dumps(table[k])}\n" for k in names if k in table)


def deployed_realtime() -> tuple[str, str]:
    """The real-time settings of deploy/axis-x.toml's [loop] and deploy/twin-x.toml's [node], as
    lines for ``start_daemon(extra=...)`` and ``start_twin(node_extra=...)``."""
    loop = tomllib.loads((DEPLOY / "axis-x.toml").read_text())["loop"]
    node = tomllib.loads((DEPLOY / "twin-x.toml").read_text())["node"]
    return _toml_lines(loop, LOOP_REALTIME), _toml_lines(node, NODE_REALTIME)


def config(clock: str = "lockstep", **axis):
    # a 3-cycle watchdog (1.2 ms) unless a test gives its own: the thresholds these tests
    # check are stated in cycles (FAULTS.md)
    axis = {**axis, "safety": {"watchdog_s": 3 * 0.4e-3, **axis.get("safety", {})}}
    return load_config({"loop": {"clock": clock}, "stream": {"queue_size": 1_000_000},
                        "axes": {"x": axis}})


class Recording(InProcessDrive):
    """The in-process drive, keeping every command that reached it and the state after it."""

    def __init__(self, plant):
        super().__init__(plant)
        self.sent, self.states = [], []

    def send(self, command):
        super().send(command)
        self.sent.append(command)
        self.states.append(self.state)


def faulty_run(plan: FaultPlan, plant, cycles: int, commands=(), actions=None, cfg=None):
    """Lockstep in-process run behind ``FaultyLink(plan)``. ``actions[n](intake, core)`` runs
    before cycle n. Returns (core, drive, link, outbox items, intake)."""
    cfg = cfg or config()
    outbox = Outbox(1_000_000)
    core = AxisCore(cfg.axes[0], cfg.loop.period_s)
    drive = Recording(plant)
    link = FaultyLink(drive, plan)
    slot = AxisSlot(core, link)
    loop = ControlLoop([slot], cfg.loop, MonotonicClock(), outbox, cfg.stream)
    intake = Intake({"x": slot}, outbox, lambda: loop.n * cfg.loop.period_s)
    for c in commands:
        intake.submit("x", c)
    actions = dict(actions or {})
    cycle = loop._cycle

    def cycle_with_actions(n):
        if n in actions:
            actions[n](intake, core)
        cycle(n)

    loop._cycle = cycle_with_actions
    loop.run(threading.Event(), max_cycles=cycles)
    items = []
    while (item := outbox.take(0.0)) is not None:
        items.append(item)
    return core, drive, link, items, intake


def events(items, kind=None):
    return [i.message for i in items if i.kind == "events"
            and (kind is None or i.message.kind is kind)]


def telemetry(items):
    return [s for i in items if i.kind == "telemetry" for s in i.message.samples]


# ---- networked rigs ------------------------------------------------------------------------
class Proc:
    """``arcdrive <args>`` in its own process group; stderr collected by a thread; ended by
    pid (SIGTERM to the group, SIGKILL if it hangs), never by name."""

    def __init__(self, args, env=None) -> None:
        self.p = subprocess.Popen([PY, "-m", "arcdrive.clients.cli", *args],
                                  stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                  stdin=subprocess.DEVNULL, start_new_session=True,
                                  env=dict(env or os.environ, PYTHONUNBUFFERED="1"))
        self.lines: list[str] = []
        self._cond = threading.Condition()
        self._reader = threading.Thread(target=self._pump, name="proc-stderr", daemon=True)
        self._reader.start()

    def _pump(self) -> None:
        for raw in self.p.stderr:
            with self._cond:
                self.lines.append(raw.decode(errors="replace"))
                self._cond.notify_all()
        with self._cond:
            self._cond.notify_all()

    def wait_line(self, text: str, timeout_s: float) -> bool:
        with self._cond:
            return self._cond.wait_for(lambda: any(text in line for line in self.lines)
                                       or self.p.poll() is not None, timeout_s) and \
                any(text in line for line in self.lines)

    def logs(self) -> list[dict]:
        with self._cond:
            return [json.loads(x) for x in self.lines if x.startswith("{")]

    def signal(self, sig) -> None:
        if self.p.poll() is None:
            try:
                os.killpg(self.p.pid, sig)
            except ProcessLookupError:
                pass

    def finish(self, timeout_s: float = 15.0) -> int:
        try:
            self.p.wait(timeout_s)
        except subprocess.TimeoutExpired:
            self.signal(signal.SIGKILL)
            self.p.wait(5)
        self._reader.join(5)
        return self.p.returncode

    def stop(self) -> int:
        self.signal(signal.SIGTERM)
        return self.finish()

    def kill(self) -> int:
        self.signal(signal.SIGKILL)
        return self.finish(5)


def twin_toml(tmp: Path, port: int, name: str = "twin", mode: str = "peer",
              node_extra: str = "") -> Path:
    cfg = tmp / f"{name}.toml"
    cfg.write_text(f'[node]\naxis = "x"\ntransport = "zenoh"\n{node_extra}'
                   f'[node.zenoh]\nmode = "{mode}"\nconnect = ["tcp/127.0.0.1:{port}"]\n')
    return cfg


def start_twin(tmp: Path, port: int, name: str = "twin", mode: str = "peer",
               node_extra: str = "") -> Proc:
    proc = Proc(["twin", "--config", str(twin_toml(tmp, port, name, mode, node_extra))])
    if not proc.wait_line("ready", 30.0):
        proc.kill()
        raise RuntimeError("the twin did not start: " + "".join(proc.lines))
    return proc


def daemon_toml(tmp: Path, *, listen=(), connect=(), mode="peer", clock="realtime",
                record: Path | None = None, extra: str = "", faults: str = "",
                watchdog_s: float = 0.0012) -> Path:
    cfg = tmp / "axis.toml"
    rec = f'record_path = "{record}"\n' if record else ""
    cfg.write_text(f"""
[loop]
clock = "{clock}"
{extra}
[zenoh]
mode = "{mode}"
listen = {json.dumps(list(listen))}
connect = {json.dumps(list(connect))}
[stream]
queue_size = 4096
[axes.x]
{rec}
[axes.x.safety]
watchdog_s = {watchdog_s}
[axes.x.drive]
backend = "zenoh"
{faults}
""")
    return cfg


def start_daemon(tmp: Path, **kw) -> Proc:
    proc = Proc(["serve", "--config", str(daemon_toml(tmp, **kw))])
    if not proc.wait_line('"ready"', 30.0):
        proc.kill()
        raise RuntimeError("the daemon did not start: " + "".join(proc.lines))
    return proc


class Client:
    """A raw zenoh client of axis x: commands with reliable, blocking publishers, everything
    the daemon publishes kept, queries answered as decoded messages."""

    def __init__(self, connect: list[str], mode: str = "peer") -> None:
        self.session = zenoh.open(zconf(connect=connect, mode=mode))
        self.cond = threading.Condition()
        self.got: dict[str, list] = {k: [] for k in ("telemetry", "events", "status")}
        self.seq = 3_000_000_000          # far from the seqs a fuzzer's payloads carry
        self.session_id, self.daemon_id = secrets.randbits(64) | 1, None
        self.pubs = {n: self.session.declare_publisher(
            keys.key(n, "x"), congestion_control=zenoh.CongestionControl.BLOCK)
            for n in ("cmd_trajectory", "cmd_control", "drive_feedback")}
        self.subs = [self.session.declare_subscriber(keys.key(k, "x"),
                                                     lambda s, k=k: self._on(k, s))
                     for k in self.got]

    def _on(self, kind, sample):
        msg = codec.decode(sample.payload.to_bytes()).message
        with self.cond:
            self.got[kind].append(msg)
            self.cond.notify_all()

    def wait_matched(self, timeout_s: float = 20.0) -> None:
        deadline = time.monotonic() + timeout_s
        for name in ("cmd_trajectory", "cmd_control"):
            while not self.pubs[name].matching_status.matching:
                assert time.monotonic() < deadline, f"no daemon subscribed to {name}"
                time.sleep(0.02)

    def wait_drive(self, timeout_s: float = 20.0) -> None:
        """Until the daemon's status shows that a drive has answered: it refuses an Enable
        before then (NOT_ALLOWED_IN_STATE, the axis NOT_READY)."""
        from arcdrive.protocol.enums import DriveState
        assert self.wait_for(lambda g: bool(g["status"]) and g["status"][-1].state is not
                             DriveState.NOT_READY, timeout_s), "no drive answered the daemon"

    def send(self, msg) -> int:
        name = "cmd_trajectory" if isinstance(msg, (m.Sinusoid, m.Move, m.MoveSequence, m.Hold,
                                                    m.Stop)) else "cmd_control"
        self.seq += 1
        self.pubs[name].put(codec.encode(self.stamp(msg), self.seq))
        return self.seq

    def stamp(self, msg):
        """``msg`` with this client's Origin: the daemon run (asked once) and its session."""
        if self.daemon_id is None:
            self.daemon_id = self.status().daemon_id
        return dataclasses.replace(msg, origin=m.Origin(self.daemon_id, self.session_id))

    def put_raw(self, name: str, data: bytes) -> None:
        self.pubs[name].put(data)

    def command(self, msg, timeout_s: float = 10.0):
        """Send and wait for the event answering it; returns it (accepted or rejected)."""
        seq, kind = self.send(msg), codec.message_type(msg)

        def answers(e):
            return e.command_seq == seq and e.command == kind and e.kind in (
                EventKind.COMMAND_ACCEPTED, EventKind.COMMAND_REJECTED)

        assert self.wait_for(lambda g: any(map(answers, g["events"])), timeout_s), \
            f"no answer to {msg}"
        with self.cond:
            return next(e for e in self.got["events"] if answers(e))

    def wait_for(self, predicate, timeout_s: float) -> bool:
        with self.cond:
            return self.cond.wait_for(lambda: predicate(self.got), timeout_s)

    def samples(self):
        with self.cond:
            return [s for t in self.got["telemetry"] for s in t.samples]

    def query_raw(self, payload: bytes, timeout_s: float = 5.0):
        replies = list(self.session.get(keys.key_query("x"), payload=payload, timeout=timeout_s))
        return [codec.decode(r.ok.payload.to_bytes()).message for r in replies if r.ok]

    def status(self) -> m.Status:
        [s] = self.query_raw(codec.encode(m.Query(QueryTopic.STATUS)))
        return s

    def counters(self) -> dict[str, float]:
        [c] = self.query_raw(codec.encode(m.Query(QueryTopic.CONFIG)))
        return {e.key[len("count."):]: e.value for e in c.entries if e.key.startswith("count.")}

    def close(self) -> None:
        self.session.close()
