"""Loopback ports for the tests that open them: never a fixed number, so two runs of the suite
on one machine (two clones, a CI run beside a developer's) cannot collide.

Each run claims a block of ``BLOCK`` ports of its own, below the kernel's ephemeral range
(32768-60999 here) so that no outgoing connection's local port falls in it: the block is the
first of ``SLOTS`` whose lock file this process can lock exclusively (held until it exits).
Within the block ports are handed out in turn, each checked bindable first, and a port is never
handed out twice in a run, so a session left lingering by one test cannot answer another.
"""
from __future__ import annotations

import fcntl
import os
import socket
import tempfile

BASE, BLOCK, SLOTS = 20000, 400, 30        # 20000-31999
_claim: dict[str, int] = {}


def _lock_block() -> int:
    for k in range(SLOTS):
        path = os.path.join(tempfile.gettempdir(), f"arcdrive-test-ports-{k}.lock")
        fd = os.open(path, os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        _claim["fd"] = fd                  # kept open: the lock lasts as long as this process
        return BASE + k * BLOCK
    raise RuntimeError(f"all {SLOTS} port blocks of {BLOCK} from {BASE} are held by other runs")


def _bindable(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def free_port() -> int:
    """The next free loopback port of this run's block."""
    if "next" not in _claim:
        _claim["base"] = _claim["next"] = _lock_block()
    while _claim["next"] < _claim["base"] + BLOCK:
        port = _claim["next"]
        _claim["next"] += 1
        if _bindable(port):
            return port
    raise RuntimeError(f"this run used all {BLOCK} ports of its block from {_claim['base']}")


def free_pair() -> int:
    """A free loopback port P of this run's block with P + 1 free too (``monitor --web P``
    serves its page on P and the viewer's data on P + 1)."""
    while True:
        port = free_port()
        if _bindable(port + 1) and free_port() == port + 1:
            return port
