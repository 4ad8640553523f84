"""``arcdrive monitor --web PORT``: rerun's web viewer on loopback, with the blueprint, loaded
in headless Chromium (Debian's package) as a remote operator's browser would."""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time

import numpy as np
import pytest
from PIL import Image

from arcdrive.clients.commands.monitor import web_viewer_url
from cli_rig import CliProcess

CHROMIUM = shutil.which("chromium")
pytestmark = [
    pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed (.ci/run installs it)"),
    # seen on this machine: the page loads rerun's application bundle (100 %), then its canvas
    # stays black in headless Chromium with SwiftShader; unsolved, so not claimed as tested
    pytest.mark.skip(reason="the web viewer's canvas renders black in headless Chromium here"),
]


def _free_pair() -> int:
    import socket
    for _ in range(50):
        with socket.socket() as a:
            a.bind(("127.0.0.1", 0))
            port = a.getsockname()[1]
        if port < 65534:
            with socket.socket() as b:
                try:
                    b.bind(("127.0.0.1", port + 1))
                    return port
                except OSError:
                    continue
    raise AssertionError("no two free neighbouring ports")


def test_the_web_viewer_shows_the_monitor_in_a_browser(daemon, endpoint, tmp_path):
    port = _free_pair()
    with CliProcess("monitor", "--web", str(port), "--idle-timeout-s", "60", "--connect", endpoint) as cli:
        cli.wait_line("web viewer: http://127.0.0.1:", timeout_s=60, stream="stderr")
        daemon.wait_for_telemetry_subscriber(estimates=True)
        daemon.publish_batches(40)
        png = tmp_path / "web.png"
        shot = subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp_path / 'profile'}", "--use-angle=swiftshader",
             "--enable-unsafe-swiftshader", "--window-size=1600,1000",
             "--timeout=45000", f"--screenshot={png}", web_viewer_url(port)[0]],
            capture_output=True, text=True, timeout=180, stdin=subprocess.DEVNULL, start_new_session=True)
        assert png.exists(), shot.stderr[-2000:]
        os.killpg(cli.proc.pid, signal.SIGTERM)
        assert cli.wait(60) == 0, cli.lines
    from pathlib import Path
    keep = Path("out/screenshots")
    keep.mkdir(parents=True, exist_ok=True)
    shutil.copy(png, keep / "monitor_web.png")
    rgb = np.asarray(Image.open(png).convert("RGB"), dtype=np.int16)
    assert rgb.std() > 10, "the page is blank"
    orange = np.all(np.abs(rgb - np.array([235, 130, 30])) <= 40, axis=-1).mean()
    assert orange > 0.001, "no θ̂ estimate drawn in the browser"
