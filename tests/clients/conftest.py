"""Fixtures of the remote-client tests: one loopback port per test, a fake daemon, leak checks.

Ports come from ``netports`` (a block of this run's own, never handed out twice), so a session
left lingering by one test can never answer another, nor one of another run.
"""
from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import psutil
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from fake_daemon import FakeDaemon  # noqa: E402
from netports import free_port  # noqa: E402


@pytest.fixture
def port() -> Iterator[int]:
    """A fresh loopback port; the test fails if a socket of this process still uses it after."""
    p = free_port()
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
    psutil.wait_procs(children, timeout=5)   # and reap them: a zombie would be seen again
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
