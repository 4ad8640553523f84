"""A twin node that can serve no more (its bus failed, its handling of a command raised) faults
its drive (0 V), says why in its log and ends the twin with DriveFault, rather than run on
answering nothing (the daemon saw only silence, the operator a twin process still up)."""
from __future__ import annotations

import logging
import os
import signal
import threading
import time

import can
import pytest
import zenoh
from can.interfaces.virtual import VirtualBus

from arcdrive.protocol import codec, keys
from arcdrive.protocol.can import cia402, frames
from arcdrive.protocol.enums import DriveState
from arcdrive.protocol.errors import DriveFault
from arcdrive.protocol.messages import DriveCommand
from arcdrive.twin import Stage
from arcdrive.twin.node.can_node import CanTwinNode
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.zenoh_node import ZenohTwinNode

from netports import free_port
from zenoh_peer import until, zconf

SYNC = can.Message(arbitration_id=frames.SYNC_COB_ID, data=b"", is_extended_id=False)


class BrokenDrive(VirtualDrive):
    """Its third SYNC raises, as a defect in the drive emulation would."""

    def __init__(self) -> None:
        super().__init__(Stage())
        self.calls = 0

    def sync(self):
        self.calls += 1
        if self.calls == 3:
            raise ZeroDivisionError("float division by zero")
        return super().sync()


def _enable(send) -> None:
    for seq, cw in enumerate((cia402.CW_SHUTDOWN, cia402.CW_SWITCH_ON,
                              cia402.CW_ENABLE_OPERATION), 1):
        send(DriveCommand(seq=seq, controlword=cw, u_v=0.5))


def test_a_sync_whose_handling_raises_faults_the_can_drive_and_stops_its_answers(caplog):
    channel = f"arcdrive-test-fail-{free_port()}"
    master = can.Bus(interface="virtual", channel=channel, receive_own_messages=False)
    drive = BrokenDrive()
    try:
        with CanTwinNode(can.Bus(interface="virtual", channel=channel), drive, 1) as node:
            def send(cmd):
                master.send(can.Message(arbitration_id=frames.rpdo1_id(1), is_extended_id=False,
                                        data=frames.encode_rpdo1(cmd)))
                master.send(SYNC)
            _enable(send)
            assert until(lambda: node.failure is not None, 5.0), drive.calls
            answers = []
            while (msg := master.recv(0.2)) is not None:
                answers.append(msg.arbitration_id)
            master.send(SYNC)                         # served no more: no answer
            assert master.recv(0.3) is None
    finally:
        master.shutdown()
    assert node.failure == "a SYNC's handling raised ZeroDivisionError: float division by zero"
    assert answers == [frames.tpdo1_id(1)] * 2
    assert drive.state is DriveState.FAULT and drive.last_applied_V == 0.0
    errors = [r for r in caplog.records if r.levelno == logging.ERROR and r.name == "arcdrive.twin"]
    assert len(errors) == 1 and errors[0].exc_info and "the twin stops serving" in errors[0].getMessage()


def test_a_failed_can_bus_ends_arcdrive_twin_with_exit_2_and_why(monkeypatch, tmp_path, capsys):
    """``arcdrive twin`` on CAN: the node's receive thread ends on the bus's error (an
    interface that went down); the twin exits 2 naming it, its drive faulted, where it
    served on before, answering nothing, until stopped."""
    from arcdrive.clients.cli import main
    down = threading.Event()
    receive = VirtualBus._recv_internal

    def recv(self, timeout):
        if down.is_set():
            raise can.CanOperationError("the interface went down")
        return receive(self, timeout)
    monkeypatch.setattr(VirtualBus, "_recv_internal", recv)
    config = tmp_path / "twin.toml"
    config.write_text(f'[node]\naxis = "x"\ntransport = "can"\n[node.can]\n'
                      f'channel = "arcdrive-test-down-{free_port()}"\n', encoding="utf-8")
    returned = threading.Event()
    timer = threading.Timer(1.0, down.set)
    # a twin that serves on (as one did) is stopped as an operator would, and then exits 0
    killer = threading.Timer(8.0, lambda: returned.is_set() or os.kill(os.getpid(), signal.SIGTERM))
    timer.start()
    killer.start()
    t0 = time.monotonic()
    try:
        rc = main(["twin", "--config", str(config)])
    finally:
        returned.set()
        timer.cancel()
        killer.cancel()
    err = capsys.readouterr().err
    assert rc == 2 and time.monotonic() - t0 < 10.0, err
    assert "twin x ready on can" in err
    assert ("arcdrive twin: twin x: the node stopped serving: the bus (its receives failing for "
            "0.5 s) raised CanOperationError: the interface went down; its drive faulted "
            "(0 V)") in err


def test_a_zenoh_twin_whose_receive_thread_raises_faults_its_drive_and_says_why():
    port = free_port()
    drive = BrokenDrive()
    with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as master:
        with ZenohTwinNode(twin_session, "x", drive) as node:
            pub = master.declare_publisher(keys.key_drive_command("x"))
            time.sleep(0.5)                               # the twin's subscriber in sight
            seq = 0

            def send(cmd):
                nonlocal seq
                seq += 1
                pub.put(codec.encode(cmd, seq))
                time.sleep(0.05)
            _enable(send)
            assert until(lambda: node.failure is not None, 5.0), drive.calls
            assert node.failure == ("the receive thread raised ZeroDivisionError: float "
                                    "division by zero")
            assert drive.state is DriveState.FAULT
            calls = drive.calls
            send(DriveCommand(seq=9, controlword=cia402.CW_ENABLE_OPERATION, u_v=0.5))
            time.sleep(0.2)
            assert drive.calls == calls                   # nothing is served any more


@pytest.mark.parametrize("fails", [False, True])
def test_serving_ends_on_its_nodes_failure_only(fails):
    from arcdrive.twin.node.app import FAILURE_POLL_S, _serve_quietly

    class Node:
        failure = None
    node, stop = Node(), threading.Event()
    timer = threading.Timer(0.2, lambda: setattr(node, "failure", "it broke") if fails
                            else stop.set())
    timer.start()
    t0 = time.monotonic()
    try:
        if fails:
            with pytest.raises(DriveFault, match="twin y: the node stopped serving: it broke;"):
                _serve_quietly(stop, None, node, "y")
        else:
            _serve_quietly(stop, None, node, "y")
    finally:
        timer.cancel()
    assert 0.2 <= time.monotonic() - t0 < 0.2 + FAILURE_POLL_S + 1.0
