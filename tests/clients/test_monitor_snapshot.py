"""``arcdrive monitor-snapshot``, run as a process as a person would: against a live
``arcdrive monitor --web PORT`` it saves the viewer's picture with its panels drawn (not the
loading screen); with nothing to render, no browser or a bad option it exits non-zero and
says why."""
from __future__ import annotations

import io
import os
import shutil
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from arcdrive.clients.monitor.sink import ESTIMATE_COLOR
from arcdrive.clients.monitor.snapshot import drawn
from chromium_rig import CHROMIUM
from cli_rig import ARCDRIVE, CliProcess, cli_env, run_cli
from netports import free_pair

SHOTS = Path("out/screenshots")  # kept for a person to look at
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not "
                                    "installed (.ci/run installs it)")


def _share(rgb: np.ndarray, color) -> float:
    return float(np.mean(np.all(np.abs(rgb - np.array(color)) <= 40, axis=-1)))


@needs_chromium
def test_a_snapshot_of_a_live_monitor_shows_its_panels(daemon, endpoint, tmp_path):
    port, png = free_pair(), tmp_path / "web.png"
    with CliProcess("monitor", "--web", str(port), "--idle-timeout-s", "120", "--connect", endpoint) as cli:
        cli.wait_line("web viewer: http://127.0.0.1:", timeout_s=60, stream="stderr")
        daemon.wait_for_telemetry_subscriber(estimates=True)
        daemon.publish_batches(40)
        shot = run_cli("monitor-snapshot", "--web", str(port), "--out", str(png),
                       "--timeout-s", "150", timeout_s=200)
        os.killpg(cli.proc.pid, signal.SIGTERM)
        assert cli.wait(60) == 0, cli.lines
    assert shot.returncode == 0, shot.stderr
    assert f"saved {png}" in shot.stdout
    SHOTS.mkdir(parents=True, exist_ok=True)
    shutil.copy(png, SHOTS / "monitor_snapshot.png")
    rgb = np.asarray(Image.open(png).convert("RGB"), dtype=np.int16)
    assert rgb.shape[1] >= 1500 and rgb.std() > 10, "the page is blank"
    # the loading screen has no θ̂ in it: the estimates' colour is the blueprint's
    assert _share(rgb, ESTIMATE_COLOR) > 0.002, "no θ̂ estimate drawn: the loading screen?"
    assert "the web viewer closes now" in cli.lines["stdout"][-1]


def _png(orange_share: float) -> bytes:
    rgb = np.full((100, 1000, 3), 250, dtype=np.uint8)   # rerun's light background
    rgb.reshape(-1, 3)[:int(orange_share * rgb.shape[0] * rgb.shape[1])] = ESTIMATE_COLOR
    out = io.BytesIO()
    Image.fromarray(rgb).save(out, format="PNG")
    return out.getvalue()


def test_the_welcome_screen_is_not_the_monitor_drawn():
    assert not drawn(_png(0.0))
    assert not drawn(_png(1.2e-4))   # rerun's "Software rasterizer" warning, on its welcome screen
    assert drawn(_png(2.9e-3))       # the least of the monitor's pictures in the suite


@needs_chromium
def test_a_page_that_never_shows_the_viewer_fails_and_says_what_it_showed(tmp_path):
    port = free_pair()   # nothing serves it: the browser shows its own error page
    shot = run_cli("monitor-snapshot", "--web", str(port), "--out", str(tmp_path / "x.png"),
                   "--timeout-s", "8", timeout_s=90)
    assert shot.returncode == 4, shot.stderr
    assert "did not render within 8 s; the page shows:" in shot.stderr
    assert not (tmp_path / "x.png").exists()


def test_without_chromium_it_says_what_to_install(tmp_path):
    env = {**cli_env(), "PATH": str(tmp_path)}   # no chromium on it
    shot = subprocess.run([ARCDRIVE, "monitor-snapshot", "--web", "47100", "--out",
                           str(tmp_path / "x.png")], capture_output=True, text=True,
                          timeout=60, env=env, stdin=subprocess.DEVNULL)
    assert shot.returncode == 2, shot.stderr
    assert "chromium is not on PATH; accepted: Debian's chromium package" in shot.stderr


@pytest.mark.parametrize("args, says", [
    (["--url", "ftp://127.0.0.1/", "--out", "{tmp}/x.png"], "accepted: an http:// or https://"),
    (["--web", "80", "--out", "{tmp}/x.png"], "accepted: the port given to monitor --web"),
    (["--web", "47100", "--out", "{tmp}/no/x.png"], "accepted: a file in an existing folder"),
])
def test_bad_options_are_refused_with_what_is_accepted(args, says, tmp_path):
    shot = run_cli("monitor-snapshot", *[a.format(tmp=tmp_path) for a in args])
    assert shot.returncode == 2, shot.stderr
    assert says in shot.stderr
