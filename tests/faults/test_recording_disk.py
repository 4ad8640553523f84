"""``arcdrive serve`` with its recording on a full or a read-only disk (a tmpfs mounted for the
test): it starts and controls, the recording degraded with one warning, the CONFIG counters
say so and count the rows lost; ``record_required = true`` refuses to start instead. And a
folder of files named in the future (a clock set back) never costs the file being written."""
from __future__ import annotations

import contextlib
import os
import subprocess
import time

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import EventKind

from fault_rig import PY, Client, Proc, start_twin
from netports import free_port


@contextlib.contextmanager
def tmpfs(path, options: str):
    path.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"mount -t tmpfs is refused here: {r.stderr.strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)


def serve_toml(tmp, port: int, record, required: bool = False):
    cfg = tmp / f"axis-{port}.toml"
    cfg.write_text(f"""
[loop]
clock = "lockstep"
[zenoh]
listen = ["tcp/127.0.0.1:{port}"]
[axes.x]
record_path = "{record}"
record_required = {str(required).lower()}
[axes.x.drive]
backend = "zenoh"
""")
    return cfg


def fill(folder) -> None:
    """Write until the tmpfs is full."""
    fd = os.open(folder / "filler", os.O_WRONLY | os.O_CREAT, 0o644)
    try:
        with contextlib.suppress(OSError):
            while True:
                os.write(fd, b"\0" * 4096)
    finally:
        os.close(fd)


@pytest.mark.parametrize("disk", ["full", "read-only"])
def test_serve_starts_and_controls_with_the_recording_degraded(tmp_path, disk):
    mount = tmp_path / "rec"
    options = "size=64k" if disk == "full" else "ro,size=64k"
    with tmpfs(mount, options):
        if disk == "full":
            fill(mount)
        port = free_port()
        daemon = Proc(["serve", "--config", str(serve_toml(tmp_path, port, mount / "x.csv"))])
        client = twin = None
        try:
            assert daemon.wait_line('"ready"', 30.0), "".join(daemon.lines)
            twin = start_twin(tmp_path, port)
            client = Client([f"tcp/127.0.0.1:{port}"])
            client.wait_matched()
            client.wait_drive()
            assert client.command(m.Enable()).kind is EventKind.COMMAND_ACCEPTED   # control runs
            first = client.counters()
            time.sleep(1.0)
            later = client.counters()
            assert first["recorder_degraded"] == later["recorder_degraded"] == 1.0
            assert later["recorder_lost_rows"] > first["recorder_lost_rows"] >= 0
            assert later["recorder_rows"] == 0.0
            assert client.command(m.Disable()).kind is EventKind.COMMAND_ACCEPTED
        finally:
            if client is not None:
                client.close()
            rc = daemon.stop()
            if twin is not None:
                twin.stop()
        assert rc == 0, "".join(daemon.lines[-10:])
        logs = daemon.logs()
        degraded = [x for x in logs if x["msg"].startswith("recording degraded")]
        assert len(degraded) == 1 and degraded[0]["level"] == "WARNING", degraded
        assert not [x for x in logs if x["level"] == "ERROR"], [x for x in logs if x["level"] == "ERROR"]
        assert not [p for p in mount.iterdir() if p.name != "filler"]   # no empty file left
        # required: refused at start, saying why and what would run
        r = subprocess.run(
            [PY, "-m", "arcdrive.clients.cli", "serve", "--config",
             str(serve_toml(tmp_path, free_port(), mount / "x.csv", required=True))],
            capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
        assert r.returncode == 2, r.stderr
        assert "cannot be written" in r.stderr and "record_required = true refuses" in r.stderr
        assert "Traceback" not in r.stderr


def test_files_named_in_the_future_never_cost_the_file_being_written(tmp_path):
    rec = tmp_path / "rec"
    rec.mkdir()
    for i in range(20):                              # as a clock set ahead leaves them
        (rec / f"x-20270601T0000{i:02d}.000000Z-0000.csv").write_text("seq\n")
    port = free_port()
    daemon = Proc(["serve", "--config", str(serve_toml(tmp_path, port, rec / "x.csv"))])
    twin = None
    try:
        assert daemon.wait_line('"ready"', 30.0), "".join(daemon.lines)
        twin = start_twin(tmp_path, port)
        pid_files = [os.readlink(f"/proc/{daemon.p.pid}/fd/{fd}")
                     for fd in os.listdir(f"/proc/{daemon.p.pid}/fd")]
        [own] = [f for f in pid_files if f.startswith(str(rec))]
        assert not own.endswith("(deleted)"), own
        size = os.path.getsize(own)
        deadline = time.monotonic() + 10
        while os.path.getsize(own) <= size and time.monotonic() < deadline:
            time.sleep(0.1)
        assert os.path.getsize(own) > size            # written, and on disk under its name
        assert len(list(rec.glob("x-*.csv"))) == 20    # record_keep, the new file among them
    finally:
        assert daemon.stop() == 0, "".join(daemon.lines[-10:])
        if twin is not None:
            twin.stop()
