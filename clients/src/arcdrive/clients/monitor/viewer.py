"""The rerun viewers the monitor starts, each bound to loopback: the viewer's gRPC server has
no access control, and rerun binds 0.0.0.0 unless told otherwise (its own ``spawn`` does), so
anyone who can reach the machine could read or send data. A remote operator watches through
an SSH tunnel to the web viewer (``--web PORT``)."""
from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
from collections.abc import Sequence
from pathlib import Path

from arcdrive.protocol.errors import ConfigError

VIEWER_PORT = 9876   # rerun's own default, where a viewer started by hand is found too
START_S = 30.0       # a viewer that does not listen within this did not start


def viewer_grpc_url(port: int) -> str:
    return f"rerun+http://127.0.0.1:{port}/proxy"


def web_viewer_url(port: int) -> tuple[str, str]:
    """(the page a browser opens, the gRPC URL the data goes to) for ``--web PORT``."""
    grpc = viewer_grpc_url(port + 1)
    return f"http://127.0.0.1:{port}/?url={urllib.parse.quote(grpc, safe='')}", grpc


def _rerun() -> str:
    return str(Path(sys.executable).with_name("rerun"))


def _start(argv: list[str], port: int, what: str) -> subprocess.Popen:
    """Start a viewer in its own process group; wait until it listens on ``port``. What it
    prints goes to an unnamed temporary file (it may outlive us and write on), quoted in the
    error when it does not start."""
    with tempfile.TemporaryFile(prefix="arcdrive-viewer-") as out:
        proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + START_S
        while not listens(port):
            if proc.poll() is not None or time.monotonic() > deadline:
                ended = proc.poll()
                _end(proc)
                out.seek(0)
                printed = out.read()[-1500:].decode(errors="replace").strip()
                how = (f"it exited with {ended}" if ended is not None
                       else f"it did not listen within {START_S:g} s")
                raise ConfigError(f"{what} did not start on port {port} ({how}; it printed: "
                                  f"{printed or 'nothing'}); accepted: a free port on this "
                                  "machine (and, for a viewer window, a display; else use "
                                  "--save FILE.rrd or --web PORT)")
            time.sleep(0.2)
    return proc


def _end(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)


def spawn_viewer(port: int = VIEWER_PORT, extra: Sequence[str] = ()) -> subprocess.Popen | None:
    """A viewer window for the operator on loopback ``port``, left open when the monitor ends
    (as rerun's ``spawn`` leaves it); None when a viewer already listens there (it is used)."""
    if listens(port):
        return None
    return _start([_rerun(), "--bind", "127.0.0.1", "--port", str(port), "--memory-limit", "75%",
                   "--expect-data-soon", *extra], port, "the rerun viewer")


@contextlib.contextmanager
def web_viewer(port: int):
    """rerun's web viewer and its gRPC server on loopback, ended by process group on exit."""
    proc = _start([_rerun(), "--serve-web", "--bind", "127.0.0.1", "--port", str(port + 1),
                   "--web-viewer-port", str(port), "--expect-data-soon"], port + 1,
                  f"the web viewer (its page on port {port})")
    try:
        print(f"web viewer: {web_viewer_url(port)[0]}", file=sys.stderr, flush=True)
        yield proc
    finally:
        _end(proc)


def listens(port: int) -> bool:
    with socket.socket() as s:
        s.settimeout(0.5)
        return s.connect_ex(("127.0.0.1", port)) == 0
