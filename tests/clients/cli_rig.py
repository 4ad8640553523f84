"""Running ``arcdrive`` commands as a user does, in tests: environment, one-shot runs, and a
long-running command whose output lines can be waited for."""
from __future__ import annotations

import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from arcdrive.clients.compose.processes import end_group

ROOT = Path(__file__).resolve().parents[2]
VENV_BIN = Path(sys.executable).parent
ARCDRIVE = str(VENV_BIN / "arcdrive")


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

    def __init__(self, *args: str, cwd: Path | None = None,
                 env: dict[str, str] | None = None) -> None:
        self.args, self.cwd, self.env = args, cwd, {**cli_env(), **(env or {})}
        self.lines: dict[str, list[str]] = {"stdout": [], "stderr": []}
        self._queue: queue.Queue = queue.Queue()

    def __enter__(self) -> CliProcess:
        self.proc = subprocess.Popen([ARCDRIVE, *self.args], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
                                     env=self.env, start_new_session=True, cwd=self.cwd)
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
        # SIGTERM first: a monitor ends the viewer it spawned in a group of its own (SIGKILL
        # left one running each time a test failed inside the block)
        end_group(self.proc, 10.0)
        self.wait()
        self.proc.stdout.close()
        self.proc.stderr.close()


def shipped_deploy(folder: Path, port: int) -> dict[str, str]:
    """The shipped deploy/ copied into ``folder``, with the one endpoint of the README's
    configs (zenoh's default 7447) moved to ``port``; returns the environment that points the
    clients there ($ARCDRIVE_CONNECT), so two runs of the suite never share a port."""
    shutil.copytree(ROOT / "deploy", folder / "deploy")
    for name in ("axis-x.toml", "twin-x.toml"):
        f = folder / "deploy" / name
        text = f.read_text()
        assert "tcp/127.0.0.1:7447" in text
        f.write_text(text.replace("tcp/127.0.0.1:7447", f"tcp/127.0.0.1:{port}"))
    return {"ARCDRIVE_CONNECT": f"tcp/127.0.0.1:{port}"}
