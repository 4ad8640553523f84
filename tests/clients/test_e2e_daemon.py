"""End to end: ``arcdrive serve`` + ``arcdrive twin`` over zenoh, driven by the remote commands.

The daemon and the twin run lockstep (each cycle waits for the twin's answer), as processes in
their own process groups; every step waits on output or events, and both are stopped with
SIGTERM (the daemon first: its safe stop needs the twin) and then checked to have exited cleanly.
"""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from arcdrive.protocol.messages import PAPER_THETA
from arcdrive.clients.recording import read_csv
from cli_rig import VENV_BIN, CliProcess, cli_env, run_cli
from rrd_read import scalar_series


@pytest.fixture
def rig(tmp_path, port, endpoint):
    (tmp_path / "axis.toml").write_text(f"""
[loop]
clock = "lockstep"
lockstep_timeout_s = 0.05
[zenoh]
listen = ["{endpoint}"]
[axes.x.drive]
backend = "zenoh"
""")
    (tmp_path / "twin.toml").write_text(f"""
[node]
axis = "x"
transport = "zenoh"
[node.zenoh]
connect = ["{endpoint}"]
""")
    with CliProcess("serve", "--config", str(tmp_path / "axis.toml")) as serve:
        serve.wait_line('"msg": "ready"', 30, stream="stderr")
        with CliProcess("twin", "--config", str(tmp_path / "twin.toml")) as twin:
            twin.wait_line("twin x ready", 30, stream="stderr")
            yield endpoint
            # the daemon first, while the twin still answers: its safe stop walks the drive to
            # disabled at 0 V; then the twin, which no drive command can reach any more
            serve.proc.terminate()  # SIGTERM, by pid
            assert serve.wait(20) == 0, serve.lines["stderr"][-5:]
            twin.proc.terminate()
            assert twin.wait(20) == 0, "\n".join(twin.lines["stderr"])


def test_remote_commands_against_the_real_daemon(rig, tmp_path):
    endpoint = rig
    status = run_cli("status", "--json", "--connect", endpoint)
    assert status.returncode == 0, status.stderr
    assert json.loads(status.stdout)["status"]["state"] == "SWITCH_ON_DISABLED"

    move = run_cli("move", "p2p", "--to", "0.05", "--vmax", "0.5", "--amax", "5", "--enable",
                   "--wait", "--connect", endpoint)
    assert move.returncode == 0, move.stderr
    accepted, report = move.stdout.splitlines()
    assert accepted.startswith("p2p to +0.050000 m") and accepted.endswith(")")
    assert report.startswith("completed after ") and "y_d = +0.050000 m" in report
    assert float(report.split("completed after ")[1].split(" s")[0]) >= 0.2 - 0.0004  # nominal

    rejected = run_cli("move", "p2p", "--to", "0.5", "--vmax", "0.5", "--amax", "5",
                       "--connect", endpoint)
    assert rejected.returncode == 3 and "OUT_OF_STROKE" in rejected.stderr

    status = run_cli("status", "--json", "--estimates", "--connect", endpoint)
    out = json.loads(status.stdout)
    assert out["status"]["state"] == "OPERATION_ENABLED"
    assert [t["name"] for t in out["estimates"]["theta"]] == [n for n, _ in PAPER_THETA]

    out_csv = tmp_path / "run.csv"
    rec = run_cli("record", "--out", str(out_csv), "--samples", "2500", "--connect", endpoint)
    assert rec.returncode == 0, rec.stderr
    assert "recorded 2500 samples in 50 batches" in rec.stdout
    data = read_csv(out_csv)
    assert len(data["t_s"]) == 2500 and np.all(np.diff(data["cycle"]) >= 1)
    assert (tmp_path / "run.estimates.csv").exists()

    rrd = tmp_path / "m.rrd"
    mon = run_cli("monitor", "--save", str(rrd), "--samples", "2500", "--connect", endpoint)
    assert mon.returncode == 0, mon.stderr
    verify = subprocess.run([str(VENV_BIN / "rerun"), "rrd", "verify", str(rrd)],
                            capture_output=True, text=True, timeout=60, env=cli_env())
    assert verify.returncode == 0, verify.stderr
    series = scalar_series(rrd)
    t, m = series["/theta/M"]
    assert len(t) > 0 and np.all((m[:, 1] <= m[:, 0]) & (m[:, 0] <= m[:, 2]))  # θ̂ within bounds

    stop = run_cli("stop", "--wait", "--disable", "--connect", endpoint)
    assert stop.returncode == 0, stop.stderr
    assert "disable: accepted" in stop.stdout
