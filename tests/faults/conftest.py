"""Fixtures of the fault tests: leaked threads and child processes fail the test.

Ports come from ``netports`` (tests/netports.py): a block of this run's own."""
from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(autouse=True)
def no_leaks():
    """Fail a test that leaves a thread of its own or a child process running."""
    before = set(threading.enumerate())
    me = psutil.Process()
    children_before = {p.pid for p in me.children(recursive=True)}
    yield
    deadline = time.monotonic() + 5.0
    while True:
        extra = [t for t in threading.enumerate() if t not in before and t.is_alive()]
        kids = [p for p in me.children(recursive=True) if p.pid not in children_before
                and p.status() != psutil.STATUS_ZOMBIE]
        if (not extra and not kids) or time.monotonic() > deadline:
            break
        time.sleep(0.05)
    assert not extra, f"threads leaked by the test: {[t.name for t in extra]}"
    assert not kids, f"processes leaked by the test: {[p.pid for p in kids]}"
