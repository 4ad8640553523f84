"""The real rerun viewer, headless, driven over its gRPC control API, for screenshot tests.

What works on this machine (software Vulkan from Debian's mesa-vulkan-drivers): start
``rerun FILE --headless --renderer vulkan``, connect a ``rerun.experimental.ViewerClient``,
poll ``get_state()`` until the recording's timeline reaches its last sample, put the time
cursor there, and take small screenshots until two in a row are the same (the timeline's
range is known before the data has streamed in), then ``save_screenshot``. (``--screenshot-to`` panicked in wgpu on a recording of the demo's size.)
The viewer binds loopback on a port of the test's own and is ended by its process group.
"""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import psutil
from PIL import Image
from rerun.experimental import ViewerClient

from cli_rig import VENV_BIN

RERUN = str(VENV_BIN / "rerun")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Shot:
    png: Path
    state: object             # the ViewerState when the screenshot was taken
    returncode: int           # the viewer's exit code after "ui.quit"
    listening: set[str]       # addresses the viewer's processes listened on
    log: str                  # what the viewer printed


def screenshot(rrd: Path, png: Path, end_s: float, size: str = "1800x1100",
               timeout_s: float = 300.0, timeline: str = "loop_time", at_s: float | None = None) -> Shot:
    """``end_s``: the last sample's loop time (loaded when the viewer's loop_time reaches it);
    the time cursor then goes to ``at_s`` (``end_s`` if not given) on ``timeline``."""
    port = free_port()
    log_path = png.with_suffix(".viewer.log")
    with open(log_path, "w") as log:
        viewer = subprocess.Popen([RERUN, str(rrd), "--headless", "--renderer", "vulkan",
                                   "--bind", "127.0.0.1", "--port", str(port), "--window-size", size],
                                  stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                  start_new_session=True)
    try:
        deadline = time.monotonic() + timeout_s
        client = _connect(f"rerun+http://127.0.0.1:{port}/proxy", viewer, deadline, log_path)
        listening = _listening(viewer.pid)
        state = _wait_loaded(client, end_s, viewer, deadline, log_path)
        client.set_time(timeline, duration=end_s if at_s is None else at_s, play_state="paused")
        _wait_still(client, max(deadline, time.monotonic() + 120.0))   # after a long load too
        _patiently(lambda: client.save_screenshot(str(png)), max(deadline, time.monotonic() + 120.0))
        state = client.get_state()
        client.run_command("ui.quit")
        returncode = viewer.wait(30)
    finally:
        if viewer.poll() is None:
            os.killpg(viewer.pid, signal.SIGTERM)
            viewer.wait(30)
    return Shot(png, state, returncode, listening, log_path.read_text(errors="replace"))


def _exited(viewer: subprocess.Popen, when: str, log_path: Path) -> AssertionError:
    """The viewer ended on its own: its exit code and the end of what it printed."""
    return AssertionError(f"the viewer exited with {viewer.returncode} {when}; it printed: "
                          f"{log_path.read_text(errors='replace')[-1500:]!r}")


def _connect(url: str, viewer: subprocess.Popen, deadline: float, log_path: Path) -> ViewerClient:
    while True:
        if viewer.poll() is not None:
            raise _exited(viewer, "before it served", log_path)
        try:
            client = ViewerClient.connect(url)
            client.get_state()
            return client
        except ConnectionError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.5)


def _wait_loaded(client: ViewerClient, end_s: float, viewer: subprocess.Popen, deadline: float,
                 log_path: Path, stall_s: float = 90.0):
    """Until the active recording's loop_time reaches the last sample of the file. A slow
    machine may take longer than ``deadline`` while the viewer keeps ingesting: the wait goes
    on as long as the loaded range grew within the last ``stall_s`` (up to three times the
    deadline's budget); a viewer that stops growing fails."""
    budget_end = time.monotonic() + 3 * max(deadline - time.monotonic(), 0.0)
    loaded, grew_at = -1.0, time.monotonic()
    while True:
        if viewer.poll() is not None:
            raise _exited(viewer, "while loading", log_path)
        state = client.get_state()
        for rec in state.recordings:
            for line in rec.timelines:
                if line.name == "loop_time" and line.end is not None:
                    if line.end * 1e-9 >= end_s - 1e-6:
                        return state
                    if line.end * 1e-9 > loaded:
                        loaded, grew_at = line.end * 1e-9, time.monotonic()
        now = time.monotonic()
        if now > deadline and (now - grew_at > stall_s or now > budget_end):
            raise AssertionError(f"the viewer did not load up to t = {end_s} s (loaded to "
                                 f"{loaded:.3f} s, last growth {now - grew_at:.0f} s ago): {state}")
        time.sleep(0.5)


def _wait_still(client: ViewerClient, deadline: float) -> None:
    """Until the picture stops changing: every chunk of the file is in and painted."""
    previous = None
    while time.monotonic() < deadline:
        shot = _patiently(lambda: client.take_screenshot(max_size=600), deadline)
        if shot == previous:
            return
        previous = shot
        time.sleep(2.0)
    raise AssertionError("the viewer's picture kept changing until the deadline")


def _patiently(call, deadline: float):
    """``call()``, again while it times out before ``deadline``: a software renderer on a
    loaded machine can take longer to paint a frame than the control API's own deadline
    (seen: "Deadline expired before operation could complete" at load 8.8 on 2 cores)."""
    while True:
        try:
            return call()
        except TimeoutError:
            if time.monotonic() > deadline:
                raise
            time.sleep(1.0)


def _listening(pid: int) -> set[str]:
    procs = [psutil.Process(pid)] + psutil.Process(pid).children(recursive=True)
    return {c.laddr.ip for p in procs for c in p.net_connections("inet") if c.status == psutil.CONN_LISTEN}


def pixels(png: Path) -> np.ndarray:
    return np.asarray(Image.open(png).convert("RGB"), dtype=np.int16)


def color_share(rgb: np.ndarray, color: tuple[int, int, int], tol: int = 40) -> float:
    """Share of the pixels within ``tol`` of ``color`` on every channel."""
    return float(np.mean(np.all(np.abs(rgb - np.array(color)) <= tol, axis=-1)))
