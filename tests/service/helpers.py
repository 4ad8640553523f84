"""Test-side pieces: a zenoh client of the daemon, and the twin as a subprocess."""
from __future__ import annotations

import dataclasses
import os
import select
import signal
import subprocess
import secrets
import sys
import threading
import time
from pathlib import Path

import zenoh
from zenoh_peer import zconf

from arcdrive.protocol import codec, keys
from arcdrive.protocol import messages as m

PY = sys.executable


class Client:
    """Sends commands to axis x and keeps everything the daemon publishes."""

    def __init__(self, port: int, axis: str = "x") -> None:
        self.axis = axis
        self.session = zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"]))
        self.cond = threading.Condition()
        self.got: dict[str, list] = {k: [] for k in ("telemetry", "events", "status", "estimates")}
        self._seq = 0
        self.session_id, self.daemon_id = secrets.randbits(64) | 1, None
        self._matched = {n: threading.Event() for n in ("cmd_trajectory", "cmd_control")}
        self._pubs, self._listeners = {}, []
        for name, ev in self._matched.items():
            pub = self._pubs[name] = self.session.declare_publisher(keys.key(name, axis))
            self._listeners.append(pub.declare_matching_listener(
                lambda status, ev=ev: ev.set() if status.matching else None))
            if pub.matching_status:
                ev.set()
        self._subs = [self.session.declare_subscriber(keys.key(k, axis),
                                                      lambda s, k=k: self._on(k, s))
                      for k in self.got]

    def _on(self, kind, sample):
        msg = codec.decode(sample.payload.to_bytes()).message
        with self.cond:
            self.got[kind].append(msg)
            self.cond.notify_all()

    def send(self, msg, timeout_s: float = 10.0) -> int:
        name = "cmd_trajectory" if isinstance(msg, (m.Sinusoid, m.Move, m.MoveSequence, m.Hold,
                                                    m.Stop)) else "cmd_control"
        assert self._matched[name].wait(timeout_s), f"no daemon subscribed to {name}"
        self._seq += 1
        self._pubs[name].put(codec.encode(self.stamp(msg), self._seq))
        return self._seq

    def stamp(self, msg):
        """``msg`` with this client's Origin: the daemon run (asked once) and its session."""
        if self.daemon_id is None:
            self.daemon_id = next(r.daemon_id for r in self.query(codec.encode(m.Query(1), 1))
                                  if isinstance(r, m.Status))
        return dataclasses.replace(msg, origin=m.Origin(self.daemon_id, self.session_id))

    def put_raw(self, name: str, data: bytes) -> None:
        assert self._matched[name].wait(10.0)
        self._pubs[name].put(data)

    def wait_for(self, predicate, timeout_s: float) -> bool:
        with self.cond:
            return self.cond.wait_for(lambda: predicate(self.got), timeout_s)

    def samples(self):
        with self.cond:
            return [s for t in self.got["telemetry"] for s in t.samples]

    def query(self, payload: bytes):
        replies = list(self.session.get(keys.key_query(self.axis), payload=payload, timeout=5.0))
        return [codec.decode(r.ok.payload.to_bytes()).message for r in replies if r.ok]

    def close(self) -> None:
        self.session.close()


def accepted(seq):
    return lambda got: any(e.command_seq == seq and e.kind == 3 for e in got["events"])


class Proc:
    """A subprocess in its own process group, ended by pid (never by name)."""

    def __init__(self, args, env=None) -> None:
        self.p = subprocess.Popen(args, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                  start_new_session=True, env=env)
        self.lines: list[str] = []

    def wait_line(self, text: str, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            r, _, _ = select.select([self.p.stderr], [], [], max(deadline - time.monotonic(), 0))
            if not r:
                break
            line = self.p.stderr.readline().decode()
            if not line:
                return False
            self.lines.append(line)
            if text in line:
                return True
        return False

    def signal(self, sig) -> None:
        if self.p.poll() is None:
            os.killpg(self.p.pid, sig)

    def finish(self, timeout_s: float = 10.0) -> int:
        try:
            out = self.p.communicate(timeout=timeout_s)[1]
        except subprocess.TimeoutExpired:
            self.signal(signal.SIGKILL)
            out = self.p.communicate()[1]
        self.lines += out.decode().splitlines(keepends=True)
        return self.p.returncode

    def kill(self) -> None:
        self.signal(signal.SIGKILL)
        self.finish(5.0)


def start_twin(tmp: Path, port: int, name: str = "twin") -> Proc:
    cfg = tmp / f"{name}.toml"
    cfg.write_text(f'[node]\naxis = "x"\ntransport = "zenoh"\n'
                   f'[node.zenoh]\nconnect = ["tcp/127.0.0.1:{port}"]\n')
    proc = Proc([PY, "-m", "arcdrive.clients.cli", "twin", "--config", str(cfg)])
    if not proc.wait_line("ready", 20.0):
        proc.kill()
        raise RuntimeError("the twin did not start: " + "".join(proc.lines))
    return proc
