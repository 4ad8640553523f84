"""``arcdrive monitor --web PORT``: rerun's web viewer on loopback with the monitor's
blueprint, loaded in headless Chromium (Debian's package) as a remote operator's browser
would, driven over the DevTools pipe (``chromium_rig``)."""
from __future__ import annotations

import os
import shutil
import signal
from pathlib import Path

import numpy as np
import psutil
import pytest
from PIL import Image

from arcdrive.clients.monitor.viewer import web_viewer_url
from arcdrive.clients.monitor.sink import ESTIMATE_COLOR
from chromium_rig import CHROMIUM, Chromium
from cli_rig import CliProcess
from netports import free_pair

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed "
                                "(.ci/run installs it)")
SHOTS = Path("out/screenshots")  # kept for a person to look at


def _share(rgb: np.ndarray, color) -> float:
    return float(np.mean(np.all(np.abs(rgb - np.array(color)) <= 40, axis=-1)))


def test_the_web_viewer_shows_the_monitor_in_a_browser(daemon, endpoint, tmp_path):
    port = free_pair()
    png = tmp_path / "web.png"
    with CliProcess("monitor", "--web", str(port), "--idle-timeout-s", "120", "--connect", endpoint) as cli:
        line = cli.wait_line("web viewer: http://127.0.0.1:", timeout_s=60, stream="stderr")
        assert web_viewer_url(port)[0] in line
        viewer = [p for p in psutil.Process(cli.proc.pid).children(recursive=True)]
        bound = {c.laddr.ip for p in viewer for c in p.net_connections("inet")
                 if c.status == psutil.CONN_LISTEN}
        assert bound == {"127.0.0.1"}, bound  # the viewer's server has no access control
        daemon.wait_for_telemetry_subscriber(estimates=True)
        daemon.publish_batches(40)
        with Chromium(tmp_path / "profile") as browser:
            browser.open(web_viewer_url(port)[0])
            browser.still_screenshot(png, timeout_s=150, every_s=3)
            console = "\n".join(browser.console)
            made = sorted(p.name for p in browser.tmp.iterdir())
        assert made, "the browser made no temporary file in its own tmp: where did they go?"
        assert not browser.tmp.exists()                  # and they went with it
        os.killpg(cli.proc.pid, signal.SIGTERM)
        assert cli.wait(60) == 0, cli.lines
    SHOTS.mkdir(parents=True, exist_ok=True)
    shutil.copy(png, SHOTS / "monitor_web.png")
    assert "panicked" not in console
    rgb = np.asarray(Image.open(png).convert("RGB"), dtype=np.int16)
    assert rgb.shape[1] >= 1500 and rgb.std() > 10, "the page is blank"
    assert _share(rgb, ESTIMATE_COLOR) > 0.002, "no θ̂ estimate drawn in the browser"
    # no leftovers: the monitor ended the web viewer it started
    assert not [p for p in psutil.process_iter(["cmdline"])
                if p.info["cmdline"] and "--web-viewer-port" in p.info["cmdline"]
                and str(port) in p.info["cmdline"]]
