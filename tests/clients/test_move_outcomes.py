"""``move --wait`` says how a move ended, as processes: ``arcdrive serve`` (and ``arcdrive
twin``, lockstep) driven by ``arcdrive`` commands. A move is done only when it ran to its end
enabled; each other ending is a non-zero exit naming it: no drive connected, the daemon
stopped mid-move, a fault, superseded."""
from __future__ import annotations

import contextlib
import json
import threading
import time
from collections.abc import Iterator

import pytest

from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.errors import CommandRejected
from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.api.session import ZenohOptions
from cli_rig import CliProcess, run_cli

SLOW_P2P = ("move", "p2p", "--to", "0.05", "--vmax", "0.01", "--amax", "1", "--enable", "--wait")


def _daemon_toml(tmp_path, endpoint: str, lockstep: bool) -> str:
    path = tmp_path / "axis.toml"
    loop = '[loop]\nclock = "lockstep"\nlockstep_timeout_s = 0.05\n' if lockstep else ""
    path.write_text(f'{loop}[zenoh]\nlisten = ["{endpoint}"]\n[axes.x.drive]\nbackend = "zenoh"\n')
    return str(path)


@contextlib.contextmanager
def _serve(tmp_path, endpoint: str, lockstep: bool = True) -> Iterator[CliProcess]:
    with CliProcess("serve", "--config", _daemon_toml(tmp_path, endpoint, lockstep)) as serve:
        serve.wait_line('"msg": "ready"', 30, stream="stderr")
        yield serve


@contextlib.contextmanager
def _twin(tmp_path, endpoint: str) -> Iterator[CliProcess]:
    (tmp_path / "twin.toml").write_text(f'[node]\naxis = "x"\ntransport = "zenoh"\n'
                                        f'[node.zenoh]\nconnect = ["{endpoint}"]\n')
    with CliProcess("twin", "--config", str(tmp_path / "twin.toml")) as twin:
        twin.wait_line("twin x ready", 30, stream="stderr")
        yield twin
        twin.proc.terminate()
        assert twin.wait(20) == 0, "\n".join(twin.lines["stderr"][-5:])


def _wait_trajectory_running(endpoint: str, timeout_s: float = 30.0,
                             beyond_m: float = -1.0) -> None:
    """Until a telemetry sample shows a trajectory running, enabled (with y beyond_m)."""
    running = threading.Event()
    want = SampleFlags.ENABLED | SampleFlags.TRAJECTORY_ACTIVE

    def on_telemetry(seq, telemetry) -> None:
        if any(s.flags & want == want and s.y_m > beyond_m for s in telemetry.samples):
            running.set()
    with DriveClient("x", ZenohOptions.resolve([endpoint])) as drive:
        with drive.subscribe_telemetry(on_telemetry):
            assert running.wait(timeout_s), "no trajectory started"


def _stop_daemon(serve: CliProcess) -> None:
    serve.proc.terminate()
    assert serve.wait(20) == 0, serve.lines["stderr"][-5:]


def test_no_drive_connected_refuses_enable_and_the_move_names_it(tmp_path, endpoint):
    """The client waits --drive-timeout-s for a drive, then exits 4 naming it, and sends no
    Enable; the daemon refuses an Enable it gets with no drive all the same."""
    with _serve(tmp_path, endpoint, lockstep=False) as serve:
        status = json.loads(run_cli("status", "--json", "--connect", endpoint).stdout)
        assert status["status"]["state"] == "NOT_READY"
        enable = run_cli("control", "enable", "--drive-timeout-s", "1", "--connect", endpoint)
        assert enable.returncode == 4, enable.stdout + enable.stderr
        assert "accepted" not in enable.stdout
        assert "no drive has answered on axis 'x' within 1 s" in enable.stderr, enable.stderr
        move = run_cli("move", "sine", "--amplitude-m", "0.01", "--omega-rad-s", "4",
                       "--duration-s", "2", "--enable", "--drive-timeout-s", "1", "--wait",
                       "--connect", endpoint)
        assert move.returncode == 4, move.stdout + move.stderr
        assert "completed" not in move.stdout and "no drive has answered" in move.stderr
        with DriveClient("x", ZenohOptions.resolve([endpoint])) as drive:
            with pytest.raises(CommandRejected, match="no drive has answered"):
                drive.enable()
        status = json.loads(run_cli("status", "--json", "--connect", endpoint).stdout)
        assert status["status"]["state"] == "NOT_READY"
        _stop_daemon(serve)


def test_a_move_enabled_before_the_twin_is_up_waits_for_it(tmp_path, endpoint):
    """The README's block pasted at once: `move --enable` runs while the twin still starts;
    it waits for the drive's first answer and runs (before, the daemon refused the Enable)."""
    with _serve(tmp_path, endpoint, lockstep=False) as serve:
        with CliProcess("move", "p2p", "--to", "0.01", "--vmax", "0.1", "--amax", "1",
                        "--enable", "--wait", "--connect", endpoint) as move:
            time.sleep(1.0)                   # the daemon has been alone for > its 50 ms
            with _twin(tmp_path, endpoint):
                rc = move.wait(60)
            said = "\n".join(move.lines["stdout"] + move.lines["stderr"])
            assert rc == 0, said
            assert "completed" in said
        _stop_daemon(serve)


def test_daemon_stopped_mid_move_is_named_not_completed(tmp_path, endpoint):
    with _serve(tmp_path, endpoint) as serve, _twin(tmp_path, endpoint):
        with CliProcess(*SLOW_P2P, "--connect", endpoint) as move:
            _wait_trajectory_running(endpoint)
            _stop_daemon(serve)
            rc = move.wait(30)
        said = "\n".join(move.lines["stdout"] + move.lines["stderr"])
        assert rc == 1, said
        assert "completed" not in said and "stopped by the daemon's shutdown" in said


def test_a_fault_and_a_superseding_stop_are_each_named(tmp_path, endpoint):
    with _serve(tmp_path, endpoint) as serve, _twin(tmp_path, endpoint):
        with CliProcess(*SLOW_P2P, "--connect", endpoint) as move:
            _wait_trajectory_running(endpoint)
            stop = run_cli("stop", "--connect", endpoint)
            assert stop.returncode == 0, stop.stderr
            rc = move.wait(30)
        assert rc == 1, move.lines
        assert any("superseded by another trajectory" in line for line in move.lines["stdout"])

        with CliProcess(*SLOW_P2P, "--connect", endpoint) as move:
            _wait_trajectory_running(endpoint)
            estop = run_cli("stop", "--emergency", "--connect", endpoint)
            assert estop.returncode == 0, estop.stderr
            rc = move.wait(30)
        said = "\n".join(move.lines["stdout"] + move.lines["stderr"])
        assert rc == 5, said
        assert "EMERGENCY_STOP" in said and "completed" not in said
        _stop_daemon(serve)


def test_axes_lists_every_axis_a_daemon_serves(tmp_path, endpoint):
    (tmp_path / "xy.toml").write_text(f'[zenoh]\nlisten = ["{endpoint}"]\n'
                                      '[axes.x.drive]\nbackend = "zenoh"\n'
                                      '[axes.lab2-y.drive]\nbackend = "zenoh"\n')
    none = run_cli("axes", "--connect", endpoint, "--timeout-s", "1")
    assert none.returncode == 2 and "cannot reach a zenoh peer" in none.stderr  # nothing listens
    with CliProcess("serve", "--config", str(tmp_path / "xy.toml")) as serve:
        serve.wait_line('"msg": "ready"', 30, stream="stderr")
        listed = run_cli("axes", "--connect", endpoint)
        assert listed.returncode == 0, listed.stderr
        lines = listed.stdout.splitlines()
        assert [line.split(":")[0] for line in lines] == ["axis lab2-y", "axis x"], lines
        assert all("state NOT_READY, law DCARC1, faults none" in line for line in lines)
        as_json = json.loads(run_cli("axes", "--json", "--connect", endpoint).stdout)
        assert sorted(as_json["axes"]) == ["lab2-y", "x"] and as_json["not_counted"] == []
        status = run_cli("status", "--connect", endpoint)
        assert "missed feedback (answers not in by the deadline" in status.stdout
        _stop_daemon(serve)
