"""``arcdrive serve`` as a real subprocess: sd_notify, JSON logs, and SIGTERM mid-move ending
with the drive disabled, zero command and the recording complete to the last sample."""
from __future__ import annotations

import csv
import json
import os
import signal
import socket

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import DriveState
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.twin import Stage
from arcdrive.service.streaming.recording_files import recordings
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.zenoh_node import ZenohTwinNode

from helpers import PY, Client, Proc, accepted
from zenoh_peer import zconf
from netports import free_port

import zenoh

PORT = free_port()                 # this run's own (tests/netports.py)


@pytest.mark.slow
def test_sigterm_mid_move_disables_the_drive_and_flushes_the_recording(tmp_path):
    record = tmp_path / "x.csv"
    cfg = tmp_path / "axis.toml"
    cfg.write_text(f"""
[loop]
clock = "lockstep"             # deterministic against the lockstep twin below
[zenoh]
listen = ["tcp/127.0.0.1:{PORT}"]
[axes.x]
record_path = "{record}"
[axes.x.drive]
backend = "zenoh"
""")
    notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    notify.bind(str(tmp_path / "notify.sock"))
    notify.settimeout(20.0)
    env = dict(os.environ, NOTIFY_SOCKET=str(tmp_path / "notify.sock"))
    daemon = Proc([PY, "-m", "arcdrive.clients.cli", "serve", "--config", str(cfg)], env=env)
    drive = VirtualDrive(Stage())
    try:
        assert notify.recv(64) == b"READY=1"
        with zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{PORT}"])) as session, \
                ZenohTwinNode(session, "x", drive):
            client = Client(PORT)
            try:
                assert client.wait_for(accepted(client.send(m.Enable())), 10), client.got["events"]
                client.send(m.Move(0.1, 0.05, 0.5, 0.0))          # a 2 s move
                assert client.wait_for(lambda g: any(
                    x.flags & F.TRAJECTORY_ACTIVE and x.y_d_m > 0.005
                    for t in g["telemetry"][-1:] for x in t.samples), 20), client.got["events"]
                assert drive.state is DriveState.OPERATION_ENABLED and drive.last_applied_V != 0
                daemon.signal(signal.SIGTERM)
                rc = daemon.finish(15)
            finally:
                client.close()
        assert rc == 0, "".join(daemon.lines)
        # the drive saw the safe stop: disabled, zero volts
        assert drive.state is DriveState.SWITCH_ON_DISABLED
        assert drive.u_V == 0.0 and drive.last_applied_V == 0.0
        states = {notify.recv(64) for _ in range(2)}
        assert b"WATCHDOG=1" in states or b"STOPPING=1" in states
    finally:
        daemon.kill()
        notify.close()
    logs = [json.loads(line) for line in daemon.lines if line.startswith("{")]
    assert logs and all({"t", "level", "logger", "msg"} <= set(r) for r in logs)
    stopped = next(r for r in logs if r["msg"] == "daemon stopped")
    [recorded] = recordings(record)                         # this start's file of the series
    with recorded.open() as f:
        rows = list(csv.DictReader(f))
    # complete: every cycle the loop ran is a row, batches numbered without a gap
    assert len(rows) == stopped["cycles"]
    seqs = sorted({int(r["seq"]) for r in rows})
    assert seqs == list(range(len(seqs)))
    cycles = [int(r["cycle"]) for r in rows]
    assert cycles == list(range(len(rows)))                 # lockstep: no cycle skipped
    assert any(int(r["flags"]) & F.TRAJECTORY_ACTIVE for r in rows)
    last = rows[-1]
    assert float(last["u_v"]) == 0.0 and not int(last["flags"]) & F.ENABLED
