"""Helpers of the deployment tests (configs, processes); a module of its own name so that it
never collides with another folder's conftest when the whole suite runs at once."""
from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import queue
import re
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path

from arcdrive.clients.compose import shipped_deploy
from arcdrive.clients.compose.processes import end_group

REPO = Path(__file__).resolve().parents[2]
DEPLOY = REPO / "deploy"
ARCDRIVE = str(Path(sys.executable).parent / "arcdrive")


def write_json(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(data, indent=1))  # JSON is JSON5
    return path


NO_SCOUTING = {"multicast": {"enabled": False}, "gossip": {"enabled": False}}


def client_json5(path: Path, endpoint: str, *, user: str | None = None, password: str | None = None,
                 certs: Path | None = None, who: str | None = None, mtls: bool = False,
                 timeout_ms: int = 3000) -> Path:
    """A zenoh client config of one identity (usrpwd and/or TLS)."""
    transport: dict = {}
    if user is not None:
        transport["auth"] = {"usrpwd": {"user": user, "password": password}}
    if certs is not None:
        tls = {"root_ca_certificate": str(certs / "ca.pem")}
        if mtls:
            tls.update(enable_mtls=True, connect_private_key=str(certs / f"{who}.key"),
                       connect_certificate=str(certs / f"{who}.pem"))
        transport["link"] = {"tls": tls}
    return write_json(path, {"mode": "client", "scouting": NO_SCOUTING, "transport": transport,
                             "connect": {"endpoints": [endpoint], "timeout_ms": timeout_ms,
                                         "exit_on_failure": True}})


def router_json5(path: Path, endpoints: Sequence[str], *, acl: dict | None = None,
                 dictionary: Path | None = None, certs: Path | None = None,
                 mtls: bool = False) -> Path:
    transport: dict = {}
    if dictionary is not None:
        transport["auth"] = {"usrpwd": {"dictionary_file": str(dictionary)}}
    if certs is not None:
        transport["link"] = {"tls": {"root_ca_certificate": str(certs / "ca.pem"),
                                     "listen_private_key": str(certs / "router.key"),
                                     "listen_certificate": str(certs / "router.pem"),
                                     "enable_mtls": mtls}}
    data = {"mode": "router", "scouting": NO_SCOUTING, "transport": transport,
            "listen": {"endpoints": list(endpoints)}}
    if acl is not None:
        data["access_control"] = acl
    return write_json(path, data)


class Proc:
    """A child process in its own process group, its output read line by line.

    ``prefix`` runs it through another command (``ip netns exec NS``). Leaving the ``with``
    block ends the group (SIGTERM, then SIGKILL after 10 s) if it is still running.
    """

    def __init__(self, *args: str, prefix: Sequence[str] = (), env: dict | None = None) -> None:
        self.argv = [*prefix, ARCDRIVE, *args]
        self.env = dict(os.environ if env is None else env, PYTHONUNBUFFERED="1", CI="true")
        for k in ("ARCDRIVE_CONNECT", "ARCDRIVE_ZENOH_CONFIG"):
            self.env.pop(k, None)
        self.lines: list[str] = []
        self._queue: queue.Queue = queue.Queue()

    def __enter__(self) -> Proc:
        self.proc = subprocess.Popen(self.argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, text=True, env=self.env,
                                     start_new_session=True)
        self._reader = threading.Thread(target=self._read, daemon=True, name="proc-reader")
        self._reader.start()
        return self

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line.rstrip("\n"))
            self._queue.put(line)

    def wait_line(self, fragment: str, timeout_s: float = 30.0) -> str:
        deadline = time.monotonic() + timeout_s
        while (remaining := deadline - time.monotonic()) > 0:
            try:
                line = self._queue.get(timeout=remaining)
            except queue.Empty:
                break
            if fragment in line:
                return line
            if self.proc.poll() is not None and self._queue.empty():
                break
        raise AssertionError(f"no line with {fragment!r} within {timeout_s} s from "
                             f"{' '.join(self.argv)}: {self.lines[-20:]}")

    def terminate(self, timeout_s: float = 20.0) -> int:
        """SIGTERM to the group; the exit code (SIGKILL if it outlives ``timeout_s``)."""
        rc = end_group(self.proc, timeout_s)
        self._reader.join(timeout=5)
        return rc

    def wait(self, timeout_s: float = 30.0) -> int:
        try:
            rc = self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"{' '.join(self.argv)} still running after {timeout_s} s: "
                                 f"{self.lines[-20:]}") from None
        self._reader.join(timeout=5)
        return rc

    def __exit__(self, *exc: object) -> None:
        if self.proc.poll() is None:
            end_group(self.proc, 10.0)
        self._reader.join(timeout=5)
        self.proc.stdout.close()


def until(predicate, timeout_s: float, step_s: float = 0.05) -> bool:
    """Poll ``predicate`` every ``step_s`` until it is true (True) or ``timeout_s`` passed."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step_s)
    return False


def run_cli(*args: str, timeout_s: float = 60.0, prefix: Sequence[str] = ()) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONUNBUFFERED="1", CI="true")
    for k in ("ARCDRIVE_CONNECT", "ARCDRIVE_ZENOH_CONFIG"):
        env.pop(k, None)
    return subprocess.run([*prefix, ARCDRIVE, *args], capture_output=True, text=True,
                          timeout=timeout_s, env=env, stdin=subprocess.DEVNULL)


def daemon_toml(path: Path, zenoh: str, axes: Sequence[str] = ("x",), clock: str = "lockstep",
                record_dir: Path | None = None) -> Path:
    """A daemon config: ``zenoh`` is the body of its [zenoh] table."""
    body = f'[loop]\nclock = "{clock}"\nlockstep_timeout_s = 0.2\n[zenoh]\n{zenoh}\n'
    for a in axes:
        body += f'[axes.{a}]\nlaw = "DCARC1"\n'
        if record_dir is not None:
            body += f'record_path = "{record_dir / (a + ".csv")}"\n'
        body += f'[axes.{a}.drive]\nbackend = "zenoh"\n[axes.{a}.safety]\nwatchdog_s = 4.0\n'
    path.write_text(body)
    return path


def twin_toml(path: Path, axis: str, zenoh: str) -> Path:
    path.write_text(f'[node]\naxis = "{axis}"\ntransport = "zenoh"\n'
                    f'[node.zenoh]\n{zenoh}\n')
    return path


_REALTIME = re.compile(r"^(cpu|fifo_priority|process_fifo_priority|spin_s|cpu_latency_us)\s*=.*\n",
                       re.M)


def shipped(name: str, tmp: Path, port: int, certs: Path, realtime: bool = False) -> Path:
    """deploy/<name> with this host's paths and port (``shipped_deploy.localized``); the
    real-time keys left out and the clock lockstep, unless ``realtime`` (then as shipped)."""
    out = shipped_deploy.localized(name, tmp, port, certs)
    if not realtime:
        # lockstep: the twins answer each SYNC before the next, so a loaded test host cannot
        # fault the 50 ms watchdog (real time is BENCHMARKS.md's, measured on a quiet host)
        out.write_text(_REALTIME.sub("", out.read_text())
                       .replace('clock = "realtime"', 'clock = "lockstep"'))
    return out


unit_exec = shipped_deploy.unit_args


def unit_value(name: str, key: str) -> str:
    """The value of ``key=`` in deploy/<name>."""
    return next(x.split("=", 1)[1] for x in (DEPLOY / name).read_text().splitlines()
                if x.startswith(f"{key}="))


@dataclasses.dataclass
class Routed:
    router: Proc
    serve: Proc
    twin_x: Proc
    twin_y: Proc
    operator: Path      # the operator's zenoh config


@contextlib.contextmanager
def routed_xy(tmp: Path, port: int, certs: Path):
    """The routed X-Y deployment in real time as shipped (router.json5 and the router as its
    unit runs it, axis-xy.toml, twin-x-routed.toml, twin-y.toml), once both twins hold their
    axes (SWITCH_ON_DISABLED, as the operator's Status shows it)."""
    from arcdrive.clients.api import DriveClient, ZenohOptions
    from arcdrive.protocol.enums import DriveState

    zenoh_cfgs = {who: shipped(f"zenoh/{who}.json5", tmp, port, certs)
                  for who in shipped_deploy.IDENTITIES}
    router = shipped("router.json5", tmp, port, certs)
    daemon = shipped("axis-xy.toml", tmp, port, certs, realtime=True)
    twins = [shipped(n, tmp, port, certs, realtime=True) for n in ("twin-x-routed.toml", "twin-y.toml")]
    with Proc("router", *shipped_deploy.router_unit_args(router)) as r:
        r.wait_line('"msg": "router ready"', 30)
        with Proc("serve", "--config", str(daemon)) as serve, \
                Proc("twin", "--config", str(twins[0])) as tx, \
                Proc("twin", "--config", str(twins[1])) as ty:
            serve.wait_line('"msg": "ready"', 30)
            tx.wait_line("twin x ready", 30)
            ty.wait_line("twin y ready", 30)
            opts = ZenohOptions.resolve(config_file=zenoh_cfgs["operator"], env={},
                                        connect_timeout_s=10.0)
            for axis in ("x", "y"):
                with DriveClient(axis, opts, reply_timeout_s=2.0) as c:
                    assert until(lambda c=c: c.status(2.0).state is DriveState.SWITCH_ON_DISABLED,
                                 20), f"axis {axis} not held by its twin"
            yield Routed(r, serve, tx, ty, zenoh_cfgs["operator"])
