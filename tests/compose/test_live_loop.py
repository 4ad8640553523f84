"""The loop closed on the running service, as processes: the twin with an undeclared ripple
off the law's 60 mm harmonics, the daemon, a recording, `arcdrive analyze --json` on that file
alone, `arcdrive augment`, the same trajectory recorded again, then a daemon restart that keeps
the learned model. Lockstep until the real-time loop holds its figures on this host."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.api.session import ZenohOptions
from arcdrive.clients.compose.demo import (AXIS, COLUMNS, _clients_placement, _run,
                                           daemon_and_twin, free_port, write_configs)
from arcdrive.clients.compose.processes import ManagedProcess
from arcdrive.protocol.extensions_toml import from_tables

pytestmark = pytest.mark.slow
RIPPLE = """
[[effects]]
kind = "position_periodic"
period_m = 0.0173
amplitude_v = 0.015
"""
# real time once it holds its figures on this machine: ARCDRIVE_LIVE_CLOCK=realtime
CLOCK = os.environ.get("ARCDRIVE_LIVE_CLOCK", "lockstep")


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "arcdrive.clients.cli", *args], capture_output=True,
                          text=True, timeout=300)


def estimates_within_bounds(path) -> tuple[int, bool]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    names = [n for n in data.dtype.names if n not in ("seq", "t_s") and not n.endswith(("_min", "_max"))]
    ok = all(np.all((data[f"{n}_min"] <= data[n]) & (data[n] <= data[f"{n}_max"])) for n in names)
    return len(names), ok


def test_record_analyze_augment_record_and_keep_it_across_a_restart(tmp_path):
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    daemon_cfg, twin_cfg = write_configs(tmp_path, endpoint, CLOCK, RIPPLE)
    connect = ["--connect", endpoint, "--axis", AXIS]
    serve = ["serve", "--config", str(daemon_cfg)]
    options = ZenohOptions.resolve([endpoint])
    with daemon_and_twin(daemon_cfg, twin_cfg, tmp_path) as daemon:
        with _clients_placement(CLOCK, lambda text: None), DriveClient(AXIS, options) as drive:
            before = _run(drive, options, tmp_path / "run1.csv", 10.0, lambda text: None)
            analyzed = cli("analyze", str(tmp_path / "run1.csv"), "--columns", COLUMNS, "--json")
            assert analyzed.returncode == 0, analyzed.stderr
            (tmp_path / "analysis.json").write_text(analyzed.stdout)
            doc = json.loads(analyzed.stdout)
            ripple = [e for e in doc["effects"] if e["kind"] == "position_periodic"]
            assert ripple and ripple[0]["params"]["period_m"] == pytest.approx(0.0173, rel=0.03)
            sent = cli("augment", str(tmp_path / "analysis.json"), *connect)
            assert sent.returncode == 0, sent.stdout + sent.stderr
            assert "accepted and kept" in sent.stdout
            after = _run(drive, options, tmp_path / "run2.csv", 10.0, lambda text: None)
            active = drive.extensions()
    assert daemon.returncode == 0, (tmp_path / "serve.log").read_text()[-2000:]
    assert after["sine"]["L2e_um"] <= 0.8 * before["sine"]["L2e_um"], (before["sine"], after["sine"])
    n_before, ok_before = estimates_within_bounds(before["estimates_file"])
    n_after, ok_after = estimates_within_bounds(after["estimates_file"])
    assert ok_before and ok_after and n_after == n_before + len(active) >= n_before + 2
    assert active == from_tables(doc["law_extensions"])
    # a new daemon process on the same config runs the learned model
    with ManagedProcess(serve, tmp_path / "serve2.log", '"msg": "ready"'):
        status = cli("status", "--json", *connect)
        assert status.returncode == 0, status.stderr
        assert from_tables(json.loads(status.stdout)["law_extensions"]) == active
        cleared = cli("augment", "--clear", *connect)
        assert cleared.returncode == 0 and "cleared" in cleared.stdout
    assert (tmp_path / f"{AXIS}.extensions.toml").read_text().count("[[extensions]]") == 0
