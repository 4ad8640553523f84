"""Fixtures of the remote-client tests: one loopback port per test, a fake daemon, leak checks.

Ports 17500-17599 belong to these tests; each test takes the next one so that a session left
lingering by one test can never answer another.
"""
from __future__ import annotations

import itertools
import os
import queue
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import psutil
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from fake_daemon import FakeDaemon  # noqa: E402

_PORTS = itertools.count(17500)
VENV_BIN = Path(sys.executable).parent
ARCDRIVE = str(VENV_BIN / "arcdrive")


@pytest.fixture
def port() -> Iterator[int]:
    """A fresh loopback port; the test fails if a socket of this process still uses it after."""
    p = next(_PORTS)
    if p > 17599:
        raise RuntimeError("the clients tests ran out of their ports 17500-17599")
    yield p
    open_sockets = [c for c in psutil.Process().net_connections("tcp")
                    if p in (c.laddr.port if c.laddr else None, c.raddr.port if c.raddr else None)
                    and c.status != psutil.CONN_TIME_WAIT]
    assert not open_sockets, f"a zenoh session on port {p} was left open: {open_sockets}"


@pytest.fixture
def endpoint(port: int) -> str:
    return f"tcp/127.0.0.1:{port}"


@pytest.fixture
def daemon(port: int) -> Iterator[FakeDaemon]:
    with FakeDaemon(port) as d:
        yield d


@pytest.fixture(autouse=True)
def no_leaks() -> Iterator[None]:
    """Fail a test that leaves a child process or a Python thread of its own running."""
    before = {t.ident for t in threading.enumerate()}
    yield
    me = psutil.Process()
    children = me.children(recursive=True)
    for child in children:  # end them (by pid) so one leak does not cascade, then fail
        child.kill()
    # zenoh's runtime threads show up as dummy threads once they have run a callback: they
    # belong to the process-wide runtime, not to the test. zenoh-python also runs callbacks on
    # "pyo3-closure" threads that end shortly after their session closes: give them 5 s.
    new = [t for t in threading.enumerate() if t.ident not in before and t.is_alive()
           and not isinstance(t, threading._DummyThread)]
    for t in new:
        if "pyo3-closure" in t.name:
            t.join(timeout=5.0)
    threads = [t for t in new if t.is_alive()]
    assert not children, f"test left child processes running: {[c.pid for c in children]}"
    assert not threads, f"test left threads running: {[t.name for t in threads]}"


def cli_env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("ARCDRIVE_CONNECT", None)
    env.pop("ARCDRIVE_ZENOH_CONFIG", None)
    env["PYTHONUNBUFFERED"] = "1"
    env["CI"] = "true"  # rerun: no usage analytics from tests
    return env


def run_cli(*args: str, timeout_s: float = 60.0) -> subprocess.CompletedProcess:
    """``arcdrive ARGS`` as a child process; killed (by pid) if it outlives ``timeout_s``."""
    return subprocess.run([ARCDRIVE, *args], capture_output=True, text=True, timeout=timeout_s,
                          env=cli_env(), stdin=subprocess.DEVNULL)


class CliProcess:
    """``arcdrive ARGS`` running in its own process group, its output read line by line.

    ``wait_line`` waits on the output itself (with a timeout), never on the clock. Leaving the
    ``with`` block ends the process group if it is still running and joins the readers.
    """

    def __init__(self, *args: str) -> None:
        self.args = args
        self.lines: dict[str, list[str]] = {"stdout": [], "stderr": []}
        self._queue: queue.Queue = queue.Queue()

    def __enter__(self) -> CliProcess:
        self.proc = subprocess.Popen([ARCDRIVE, *self.args], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
                                     env=cli_env(), start_new_session=True)
        self._readers = [threading.Thread(target=self._read, args=(name, stream), daemon=True,
                                          name=f"cli-{name}")
                         for name, stream in (("stdout", self.proc.stdout),
                                              ("stderr", self.proc.stderr))]
        for t in self._readers:
            t.start()
        return self

    def _read(self, name: str, stream) -> None:
        for line in stream:
            self.lines[name].append(line.rstrip("\n"))
            self._queue.put((name, line.rstrip("\n")))

    def wait_line(self, fragment: str, timeout_s: float = 10.0, stream: str = "stdout") -> str:
        deadline = time.monotonic() + timeout_s
        while (remaining := deadline - time.monotonic()) > 0:
            try:
                name, line = self._queue.get(timeout=remaining)
            except queue.Empty:
                break
            if name == stream and fragment in line:
                return line
        raise AssertionError(f"no {stream} line with {fragment!r} within {timeout_s} s; "
                             f"got {self.lines}")

    def wait(self, timeout_s: float = 30.0) -> int:
        rc = self.proc.wait(timeout=timeout_s)
        for t in self._readers:
            t.join(timeout=5.0)
        return rc

    def kill9(self) -> int:
        os.killpg(self.proc.pid, signal.SIGKILL)
        return self.wait()

    def __exit__(self, *exc: object) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.wait()
        self.proc.stdout.close()
        self.proc.stderr.close()
