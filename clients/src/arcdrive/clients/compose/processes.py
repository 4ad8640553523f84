"""Child processes of the composer (demo): each in its own process group, its output in a log
file, readiness by a line it prints, and an end by SIGTERM to the group, SIGKILL if it hangs."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

from arcdrive.protocol.errors import TransportError, TransportTimeout


def end_group(proc: subprocess.Popen, timeout_s: float = 20.0, kill_wait_s: float = 10.0) -> int:
    """End ``proc`` and its process group: SIGTERM (for the daemon, its safe stop), SIGKILL if
    it outlives ``timeout_s``; its exit code. A process already ended is only reaped."""
    try:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
        return proc.wait(timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        return proc.wait(kill_wait_s)
    except ProcessLookupError:
        return proc.wait(kill_wait_s)


class ManagedProcess:
    """``arcdrive <args>`` as a child; use as a context manager so it always ends."""

    def __init__(self, args: list[str], log_path: Path, ready_text: str, ready_timeout_s: float = 60.0) -> None:
        self.args, self.log_path, self.ready_text = args, log_path, ready_text
        self.ready_timeout_s = ready_timeout_s
        self._ready = threading.Event()
        self.proc: subprocess.Popen | None = None
        self.returncode: int | None = None

    def __enter__(self) -> "ManagedProcess":
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "arcdrive.clients.cli", *self.args], stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env, start_new_session=True, text=True)
        self._reader = threading.Thread(target=self._pump, name=f"log-{self.args[0]}", daemon=True)
        self._reader.start()
        if not self._ready.wait(self.ready_timeout_s):
            self.stop()
            raise TransportTimeout(f"arcdrive {self.args[0]} did not print {self.ready_text!r} within "
                                   f"{self.ready_timeout_s:g} s; see {self.log_path}")
        if self.proc.poll() is not None:
            raise TransportError(f"arcdrive {self.args[0]} exited with {self.proc.returncode}; see {self.log_path}")
        return self

    def _pump(self) -> None:
        with self.log_path.open("w") as log:
            for line in self.proc.stdout:
                log.write(line)
                log.flush()
                if self.ready_text in line:
                    self._ready.set()
        self._ready.set()   # it exited: wake the waiter, which then sees poll() != None

    def stop(self, timeout_s: float = 20.0) -> int:
        """SIGTERM to the process group (the daemon's safe stop), SIGKILL if it has not ended."""
        if self.proc is None or self.returncode is not None:
            return self.returncode or 0
        self.returncode = end_group(self.proc, timeout_s, kill_wait_s=5.0)
        self._reader.join(5)
        return self.returncode

    def __exit__(self, *exc: object) -> None:
        self.stop()
