"""Fixtures of the daemon tests: a leak check on threads. Builders live in loop_rig.py
(a conftest is not importable by name once several test folders each have one)."""
from __future__ import annotations

import threading
import time

import pytest


@pytest.fixture(autouse=True)
def no_leaked_threads():
    """Fail a test that leaves a Python thread of its own running."""
    before = set(threading.enumerate())
    yield
    deadline = time.monotonic() + 5.0
    while True:
        extra = [t for t in threading.enumerate() if t not in before and t.is_alive()]
        if not extra or time.monotonic() > deadline:
            break
        extra[0].join(0.1)
    assert not extra, f"threads leaked by the test: {[t.name for t in extra]}"
