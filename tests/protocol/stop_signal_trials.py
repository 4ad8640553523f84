"""SIGTERM delivered at every bytecode of one stop-wait, one trial per bytecode; run as a script.

``python stop_signal_trials.py stop_signals|event`` waits, in the main thread, with the
shipped ``StopSignals.wait`` or with the lock-taking pattern (a handler that sets a
``threading.Event`` the loop waits on). Trial k sends SIGTERM to this process at the k-th
bytecode executed inside the wait (sys.settrace, opcode events: every frame below the call
too), so a signal lands in each place the wait can be, its locks' hold windows included. A
watchdog thread ends the process with exit 3 and "stuck at bytecode k" if a trial does not
end within 5 s, and every trial must see the request: either the wait returned True, or the
next ``wait(0)`` does. Prints "trials N" and exits 0 when no trial stuck or lost it.
"""
from __future__ import annotations

import os
import signal
import sys
import threading
import time

from arcdrive.runtime.stop_signals import StopSignals

TIMEOUT_S = 0.02           # one wait's timeout: a late signal makes a trial time out first


class EventPattern:
    """The lock-taking pattern: ``signal.signal(s, lambda *_: stop.set())``; ``stop.wait(t)``."""

    def __enter__(self) -> EventPattern:
        self.stop = threading.Event()
        self.previous = signal.signal(signal.SIGTERM, lambda *_: self.stop.set())
        return self

    def __exit__(self, *exc: object) -> None:
        signal.signal(signal.SIGTERM, self.previous)

    def wait(self, timeout_s: float) -> bool:
        return self.stop.wait(timeout_s)


def trial(make, k: int) -> tuple[bool, bool]:
    """(whether bytecode k was reached inside the wait, whether the request was seen)."""
    count = [0]

    def tracer(frame, event, arg):
        frame.f_trace_opcodes = True
        if event == "opcode":
            count[0] += 1
            if count[0] == k:
                os.kill(os.getpid(), signal.SIGTERM)
        return tracer

    with make() as stop:
        sys.settrace(tracer)
        try:
            seen = stop.wait(TIMEOUT_S)
        finally:
            sys.settrace(None)
        if count[0] < k:                   # the wait ended before bytecode k: no signal sent
            return False, True
        return True, seen or stop.wait(1.0)


def main(kind: str) -> int:
    make = {"stop_signals": lambda: StopSignals((signal.SIGTERM,)), "event": EventPattern}[kind]
    current = {"k": 0, "t": time.monotonic()}

    def watchdog() -> None:
        while True:
            time.sleep(0.5)
            if time.monotonic() - current["t"] > 5.0:
                print(f"stuck at bytecode {current['k']}", flush=True)
                os._exit(3)

    threading.Thread(target=watchdog, daemon=True).start()
    k = 0
    while True:
        k += 1
        current.update(k=k, t=time.monotonic())
        reached, seen = trial(make, k)
        if not reached:
            break
        if not seen:
            print(f"request lost at bytecode {k}", flush=True)
            return 4
    print(f"trials {k - 1}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
