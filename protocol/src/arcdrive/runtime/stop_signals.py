"""SIGTERM and SIGINT as a stop request, taken without a lock whatever the process was doing.

A Python signal handler runs in the main thread between two bytecodes, wherever that thread
is: inside ``threading.Event.wait`` or ``queue.Queue.get`` too, while they hold their own
lock. A handler that then calls ``Event.set()`` or ``Queue.put()`` waits for that lock, held by
the thread it runs on, forever, and the process ignores every later SIGTERM until it is
killed: no STOPPING=1, no safe stop. That is how ``arcdrive router`` outlived SIGTERM by 20 s
in a full test run (and, once before, a daemon), which ended a 10-run streak.

So the handler here does nothing. CPython's C-level handler writes each signal's number to
the wakeup fd (``signal.set_wakeup_fd``), and the request is read from that socket:
``wait(timeout_s)`` in the thread that loops (the daemon's and the router's main loops), or
``watch(callback)``, which calls ``callback`` from a thread of its own, where locks are taken
as anywhere else (the twin's stop event, the record and monitor sessions' queues).

    with StopSignals() as stop:
        while not stop.wait(0.1):
            ...                                  # ping the watchdog
    with StopSignals((signal.SIGTERM,)) as stop:
        stop.watch(recorder.stop)
        recorder.run()

Enter and leave it in the main thread (Python sets signal handlers only there); the previous
handlers and wakeup fd come back on exit.
"""
from __future__ import annotations

import select
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterable

STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT)
_CLOSING = 0          # not a signal number: __exit__ wakes the watcher with it


def _ignore(signum: int, frame: object) -> None:
    """The Python-level handler: none of the work (see the module's docstring)."""


class StopSignals:
    def __init__(self, signals: Iterable[signal.Signals] = STOP_SIGNALS) -> None:
        self.signals = frozenset(int(s) for s in signals)
        self.signum: int | None = None            # the first stop signal received
        self._watcher: threading.Thread | None = None

    def __enter__(self) -> StopSignals:
        self._r, self._w = socket.socketpair()
        for s in (self._r, self._w):
            s.setblocking(False)
        self._previous_fd = signal.set_wakeup_fd(self._w.fileno(), warn_on_full_buffer=False)
        self._previous = {s: signal.signal(s, _ignore) for s in self.signals}
        return self

    def __exit__(self, *exc: object) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)
        signal.set_wakeup_fd(self._previous_fd)
        if self._watcher is not None:
            self._w.send(bytes([_CLOSING]))
            self._watcher.join(timeout=5)
        self._r.close()
        self._w.close()

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def wait(self, timeout_s: float | None) -> bool:
        """True once a stop signal has arrived (now or before); False after ``timeout_s``.
        One thread waits: the loop's, or the watcher's."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while self.signum is None:
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                return False
            readable, _, _ = select.select([self._r], [], [], remaining)
            if readable and self._drain():
                return self.signum is not None
        return True

    def _drain(self) -> bool:
        """Take the signal numbers written so far; True when __exit__ asked the watcher to end."""
        closing = False
        while True:
            try:
                data = self._r.recv(512)
            except BlockingIOError:
                return closing
            for n in data:
                if n == _CLOSING:
                    closing = True
                elif n in self.signals and self.signum is None:
                    self.signum = n

    def watch(self, callback: Callable[[], object]) -> None:
        """Call ``callback`` once, from a thread of this object's, when a stop signal arrives."""
        if self._watcher is not None:
            raise RuntimeError("StopSignals.watch: one callback per StopSignals")

        def run() -> None:
            if self.wait(None):
                callback()

        self._watcher = threading.Thread(target=run, name="stop-signals", daemon=True)
        self._watcher.start()
