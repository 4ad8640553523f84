"""``arcdrive move / stop / status`` against the fake daemon, as a user runs them."""
from __future__ import annotations

import json

import pytest

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.clients.cli import main
from arcdrive.protocol.enums import Fault, SampleFlags
from arcdrive.protocol.errors import DriveFault
from arcdrive.protocol.messages import Disable, Enable, Move, Sinusoid, Stop, Telemetry
from cli_rig import run_cli


def test_move_p2p_process_is_accepted_completes_and_reports(daemon, endpoint):
    daemon.start_loop()
    done = run_cli("move", "p2p", "--to", "0.05", "--vmax", "0.5", "--amax", "5", "--enable",
                   "--wait", "--connect", endpoint)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("p2p to +0.050000 m (v_max 0.5 m/s, a_max 5 m/s², dwell 0 s): "
                               "accepted (seq ")
    assert float(lines[1].split("completed after ")[1].split(" s")[0]) == pytest.approx(0.2, abs=0.001)
    assert "y_d = +0.050000 m, e = +1.000 µm" in lines[1]
    assert daemon.commands[:2] == [Enable(), Move(0.05, 0.5, 5.0, 0.0)]


def test_move_sine_waits_for_its_duration(daemon, endpoint, capsys):
    daemon.start_loop()
    rc = main(["move", "sine", "--amplitude-m", "0.01", "--omega-rad-s", "20", "--duration-s",
               "0.3", "--enable", "--wait", "--connect", endpoint])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "sine +0.000000 m + 0.010000 m · sin(20 rad/s · t) for 0.3 s: accepted" in out
    duration = float(out.split("completed after ")[1].split(" s")[0])
    assert duration == pytest.approx(0.3, abs=0.001)
    assert daemon.commands[-1] == Sinusoid(0.01, 20.0, 0.0, 0.3)


def test_rejected_move_prints_the_reason_and_exits_3(daemon, endpoint, capsys):
    rc = main(["move", "p2p", "--to", "0.5", "--vmax", "0.5", "--amax", "5", "--enable",
               "--connect", endpoint])
    err = capsys.readouterr().err
    assert rc == 3
    assert "rejected MOVE" in err and "OUT_OF_STROKE" in err and "beyond ±0.19 m" in err


def test_stop_while_moving_holds(daemon, endpoint, capsys):
    daemon.start_loop()
    assert main(["move", "p2p", "--to", "-0.15", "--vmax", "0.1", "--amax", "1", "--enable",
                 "--connect", endpoint]) == 0
    assert main(["stop", "--wait", "--disable", "--connect", endpoint]) == 0
    out = capsys.readouterr().out
    assert "stop: accepted" in out and "holding at y_d = -0.0" in out and "disable: accepted" in out
    assert daemon.commands[-2:] == [Stop(), Disable()]


def test_status_json(daemon, endpoint, capsys):
    assert main(["status", "--json", "--estimates", "--config", "--connect", endpoint]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"]["state"] == "SWITCH_ON_DISABLED"
    assert out["status"]["law"] == "DCARC1" and out["status"]["faults"] == []
    assert [t["name"] for t in out["estimates"]["theta"]][:3] == ["M", "B", "A_f"]
    assert out["config"]["stroke.max_m"] == {"value": 0.19, "unit": "m"}


def test_status_timeout_is_clear_and_exits_4(daemon, endpoint, capsys):
    daemon.query_mode = "silent"
    assert main(["status", "--timeout-s", "0.5", "--connect", endpoint]) == 4
    assert "no reply to the STATUS query on arcdrive/x/query within 0.5 s" in capsys.readouterr().err


def test_status_without_daemon_exits_2(port, capsys):
    assert main(["status", "--timeout-s", "0.3", "--connect", f"tcp/127.0.0.1:{port}"]) == 2
    assert "Is `arcdrive serve` running" in capsys.readouterr().err


def test_fault_during_a_waited_move_is_a_drive_fault(daemon, endpoint):
    daemon.start_loop()
    with DriveClient("x", ZenohOptions.resolve([endpoint], env={})) as drive:
        drive.enable()

        def fault_once_moving(seq: int, tel: Telemetry) -> None:
            if not daemon.faults and any(s.flags & SampleFlags.TRAJECTORY_ACTIVE for s in tel.samples):
                daemon.raise_fault(Fault.TRACKING_ERROR)

        with drive.subscribe_telemetry(fault_once_moving):
            with pytest.raises(DriveFault, match="TRACKING_ERROR|faulted during the trajectory"):
                drive.move_p2p(0.1, 0.1, 1.0, wait=True, wait_timeout_s=20)


def test_the_status_text_says_a_cycle_is_an_exchange_not_a_sync():
    """With the split exchange every 4th SYNC the loop's mean cycle period is 1.6 ms (3.2 ms
    at the shipped 8th), not the 0.4 ms of T_s; the line says which period it shows."""
    import dataclasses

    from arcdrive.clients.commands.status import text_lines
    from arcdrive.protocol import samples

    s = samples.all_messages()["Status"]
    s = dataclasses.replace(s, stats=dataclasses.replace(s.stats, period_s=0.0016))
    line = text_lines(s, None, None)[1]
    assert "mean cycle period 1.6 ms (a cycle is one exchange with the drives: every " \
           "loop.split_every SYNCs once split)" in line, line
