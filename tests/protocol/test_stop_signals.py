"""StopSignals: SIGTERM taken at any bytecode without a lock, so a stop is never lost or stuck.

A handler calling ``threading.Event.set()`` while the main thread waits on that event can
hang a process such as ``arcdrive router`` for 20 s after SIGTERM: the signal comes while
Event.wait holds its own lock. ``stop_signal_trials.py`` sends SIGTERM at every bytecode of one
wait, and finds that hang in the Event pattern deterministically.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from arcdrive.runtime.stop_signals import StopSignals

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PACKAGES = [ROOT / p / "src" for p in ("protocol", "twin", "service", "clients")]


def _trials(kind: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(HERE / "stop_signal_trials.py"), kind],
                          capture_output=True, text=True, timeout=300)


def test_a_sigterm_at_any_bytecode_of_the_wait_is_seen_and_never_hangs():
    r = _trials("stop_signals")
    assert r.returncode == 0, (r.stdout, r.stderr)
    trials = int(r.stdout.split("trials ")[1])
    assert trials >= 20, r.stdout          # the wait and the select below it, every bytecode


def test_the_trials_find_the_hang_of_the_event_pattern():
    r = _trials("event")
    assert r.returncode == 3, (r.stdout, r.stderr)
    assert "stuck at bytecode" in r.stdout


def test_wait_times_out_without_a_signal_and_returns_at_once_after_one():
    with StopSignals((signal.SIGTERM,)) as stop:
        t0 = time.monotonic()
        assert stop.wait(0.05) is False and not stop.requested
        assert time.monotonic() - t0 >= 0.05
        os.kill(os.getpid(), signal.SIGTERM)
        assert stop.wait(5.0) is True and stop.signum == signal.SIGTERM
        assert stop.wait(0) is True        # it stays requested


def test_other_signals_are_not_a_stop_and_handlers_come_back_on_exit():
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGUSR1)
    seen = []
    signal.signal(signal.SIGUSR1, lambda *_: seen.append(1))
    try:
        with StopSignals((signal.SIGTERM,)) as stop:
            os.kill(os.getpid(), signal.SIGUSR1)          # its own handler, written to the fd too
            assert stop.wait(0.1) is False and seen == [1]
        assert signal.getsignal(signal.SIGTERM) is before[0]
    finally:
        signal.signal(signal.SIGUSR1, before[1])
    assert signal.set_wakeup_fd(-1) == -1                 # the wakeup fd was given back too


def test_watch_calls_back_once_from_its_own_thread():
    called = []
    done = threading.Event()

    def callback():
        called.append(threading.current_thread() is threading.main_thread())
        done.set()

    with StopSignals((signal.SIGTERM,)) as stop:
        stop.watch(callback)
        os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGTERM)
        assert done.wait(5.0)
        time.sleep(0.05)
    assert called == [False]


def test_no_process_installs_a_signal_handler_of_its_own():
    """Every entry point takes SIGTERM/SIGINT through StopSignals, whose handler does nothing."""
    offenders = [f"{path.relative_to(ROOT)}:{n}"
                 for src in PACKAGES for path in src.rglob("*.py")
                 if path.name != "stop_signals.py"
                 for n, line in enumerate(path.read_text().splitlines(), 1)
                 if "signal.signal(" in line]
    assert not offenders, offenders
