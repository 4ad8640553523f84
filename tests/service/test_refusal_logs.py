"""A drive that refuses frames or commands says so in its log, with why: the first refusal at
once, then at most every 10 s with what came since, the totals at close; over CAN (a bad
split frame, a bad RPDO1) and over zenoh (a message that is no drive command). The daemon's
CAN link says so of the answers it refuses (another frame layout)."""
from __future__ import annotations

import logging
import time

import can
import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol import messages as m
from arcdrive.protocol.can import fd, frames
from arcdrive.service.drive.can_link import CanDrive
from arcdrive.twin import Stage
from arcdrive.twin.node.can_node import CanTwinNode
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.runtime.refusal_report import LOOK_S, RefusalReport
from arcdrive.twin.node.zenoh_node import ZenohTwinNode

from helpers import zconf
from netports import free_port
from zenoh_peer import until


def _warnings(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records
            if r.name == "arcdrive.twin" and r.levelno == logging.WARNING]


def test_the_first_refusal_is_logged_at_once_then_what_came_since_every_10_s(caplog):
    counts = {"a": 0, "b": 0}
    why = ["nothing yet"]
    report = RefusalReport("axis x: the drive", lambda: dict(counts), lambda: why[0],
                           logging.getLogger("arcdrive.twin"))
    caplog.set_level(logging.INFO, logger="arcdrive.twin")
    report.check(100.0)
    assert _warnings(caplog) == []                       # nothing refused, nothing said
    counts["a"], why[0] = 2, "HZ_HEAD frame has 20 data bytes"
    report.check(100.0 + LOOK_S / 2)                     # the counters not read again yet
    assert _warnings(caplog) == []
    report.check(100.5)
    counts["a"], counts["b"] = 5, 1
    report.check(105.0)                                  # within 10 s of the line: held
    assert _warnings(caplog) == ["axis x: the drive refused: a 2; the last: HZ_HEAD frame has "
                                 "20 data bytes"]
    why[0] = "no reason"
    report.check(110.5)                                  # 10 s on: what came since the line
    assert _warnings(caplog)[1:] == ["axis x: the drive refused: a 3, b 1; the last: no reason"]
    report.check(130.0)                                  # nothing new: no line
    assert report.lines == 2
    report.close()
    assert caplog.records[-1].getMessage() == "axis x: the drive refused while serving: a 5, b 1"


def test_a_node_that_refused_nothing_closes_without_a_line(caplog):
    caplog.set_level(logging.INFO, logger="arcdrive.twin")
    report = RefusalReport("axis x: the drive", lambda: {"a": 0}, lambda: None,
                           logging.getLogger("arcdrive.twin"))
    report.check(0.0)
    report.close()
    assert [r for r in caplog.records if r.name == "arcdrive.twin"] == []


def test_the_can_drive_logs_a_bad_rpdo1_and_a_bad_split_frame_with_why(caplog):
    caplog.set_level(logging.INFO, logger="arcdrive.twin")
    channel = f"arcdrive-test-refusals-{free_port()}"
    master = can.Bus(interface="virtual", channel=channel)
    ids = fd.Ids(1)
    try:
        with CanTwinNode(can.Bus(interface="virtual", channel=channel), VirtualDrive(Stage()),
                         1, axis="x") as node:
            master.send(can.Message(arbitration_id=frames.rpdo1_id(1), data=bytes(3),
                                    is_extended_id=False))
            master.send(can.Message(arbitration_id=ids.hz_head, data=bytes(20), is_fd=True,
                                    is_extended_id=False))
            master.send(can.Message(arbitration_id=frames.SYNC_COB_ID, data=b"",
                                    is_extended_id=False))
            assert until(lambda: _warnings(caplog), 5.0)
            assert _warnings(caplog) == [
                "axis x: the drive at node 1 refused: RPDO1 malformed 1, split frames malformed "
                f"1; the last: HZ_HEAD frame has 20 data bytes; at least {fd.HZ_HEAD.size} are "
                "needed"]
            assert (node.malformed, node.horizons.malformed) == (1, 1)
    finally:
        master.shutdown()
    assert caplog.records[-1].getMessage() == ("axis x: the drive at node 1 refused while "
                                               "serving: RPDO1 malformed 1, split frames "
                                               "malformed 1")


def test_the_zenoh_drive_logs_what_is_no_drive_command_with_why(caplog):
    caplog.set_level(logging.INFO, logger="arcdrive.twin")
    port = free_port()
    with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as client:
        with ZenohTwinNode(twin_session, "x", VirtualDrive(Stage())) as node:
            pub = client.declare_publisher(keys.key_drive_command("x"))
            assert until(lambda: pub.put(codec.encode(m.Enable(), 1)) or node.malformed, 5.0)
            assert _warnings(caplog)[0].startswith(
                "axis x: the drive refused: commands malformed ")
            assert _warnings(caplog)[0].endswith(
                "the last: a Enable on the drive's command key, where DriveCommand or "
                "DriveHorizon is accepted")
        assert caplog.records[-1].getMessage().startswith(
            "axis x: the drive refused while serving: commands malformed ")


def test_the_daemon_link_logs_an_answer_of_another_frame_layout_with_why(caplog):
    """A drive of another protocol version answers: its FB_HEAD is refused, counted, and the
    daemon's log names both layouts."""
    caplog.set_level(logging.INFO, logger="arcdrive.drive")
    channel = f"arcdrive-test-layout-{free_port()}"
    drive = can.Bus(interface="virtual", channel=channel)
    link = CanDrive("virtual", channel, 1)
    try:
        ids = fd.Ids(1)
        head = bytearray(fd.answer_frames(m.DriveHorizonFeedback(
            seq=1, statusword=0x0627, position_counts=0, sync=9, held=3, start=0))[0])
        head[fd.FB_HEAD.size - 1] = 1                    # the f64 layout's number
        drive.send(can.Message(arbitration_id=ids.fb_head, data=bytes(head), is_fd=True,
                               is_extended_id=False))
        assert until(lambda: link.receive(0.0) is None and link.counters()["feedback_malformed"], 5.0)
        lines = [r.getMessage() for r in caplog.records if r.name == "arcdrive.drive"]
        assert lines == [f"CAN {channel}: the answers of the drive at node 1 refused: split answers "
                         "malformed 1; the last: FB_HEAD of frame layout 1; this master reads layout "
                         "3 only: the peer runs another arcdrive protocol version"]
    finally:
        link.close()
        drive.shutdown()
    assert caplog.records[-1].getMessage() == (f"CAN {channel}: the answers of the drive at node 1 "
                                               "refused while serving: split answers malformed 1")


def _slow_safety_input(monkeypatch, module):
    """The node's SafetyInput takes 0.5 s to declare: the window in which the node's own
    threads already serve while its constructor still runs."""
    real = module.SafetyInput

    def slow(*args, **kwargs):
        time.sleep(0.5)
        return real(*args, **kwargs)
    monkeypatch.setattr(module, "SafetyInput", slow)


def test_the_zenoh_twin_answers_commands_that_come_while_it_is_still_starting(monkeypatch):
    """The daemon runs first and its commands reach the twin's receive thread before the
    constructor is done: each is answered (a thread that met a half-built node died, and the
    twin never answered again)."""
    import threading

    from arcdrive.protocol.can import cia402
    from arcdrive.protocol.messages import DriveCommand
    from arcdrive.twin.node import zenoh_node
    _slow_safety_input(monkeypatch, zenoh_node)
    port = free_port()
    answers, done = [], threading.Event()
    with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as client:
        client.declare_subscriber(keys.key_drive_feedback("x"), lambda s: answers.append(1))
        pub = client.declare_publisher(keys.key_drive_command("x"))

        def master():
            seq = 0
            while not done.is_set():
                seq += 1
                pub.put(codec.encode(DriveCommand(seq=seq, controlword=cia402.CW_SHUTDOWN,
                                                  u_v=0.0), seq))
                time.sleep(0.005)
        sender = threading.Thread(target=master, daemon=True)
        sender.start()
        try:
            with ZenohTwinNode(twin_session, "x", VirtualDrive(Stage())):
                seen = len(answers)
                assert until(lambda: len(answers) > seen + 20, 5.0), len(answers)
        finally:
            done.set()
            sender.join(2.0)


def test_the_can_twin_answers_syncs_that_come_while_it_is_still_starting(monkeypatch, caplog):
    """As over zenoh: SYNCs on the bus while the node's constructor still runs are answered,
    and no callback fails on a half-built node (canopen logs such a failure and goes on)."""
    import threading

    from arcdrive.twin.node import can_node
    _slow_safety_input(monkeypatch, can_node)
    port = free_port()
    channel = f"arcdrive-test-starting-{port}"
    master = can.Bus(interface="virtual", channel=channel)
    done = threading.Event()

    def syncs():
        while not done.is_set():
            master.send(can.Message(arbitration_id=frames.SYNC_COB_ID, data=b"",
                                    is_extended_id=False))
            time.sleep(0.005)
    sender = threading.Thread(target=syncs, daemon=True)
    try:
        with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as session:
            sender.start()
            with CanTwinNode(can.Bus(interface="virtual", channel=channel),
                             VirtualDrive(Stage()), 1, safety=session, axis="x"):
                tpdo = frames.tpdo1_id(1)
                answers = 0
                deadline = time.monotonic() + 5.0
                while answers < 20 and time.monotonic() < deadline:
                    msg = master.recv(0.1)
                    answers += msg is not None and msg.arbitration_id == tpdo
                assert answers >= 20, answers
        failed = [r.getMessage() for r in caplog.records if r.levelno >= logging.ERROR]
        assert failed == []
    finally:
        done.set()
        sender.join(2.0)
        master.shutdown()


def test_the_drives_own_stop_says_where_and_what_it_refused_since_it_started():
    drive = VirtualDrive(Stage())
    drive.grid = 4_217
    drive._refused_before = (2, 3)                        # as two earlier laws left them
    assert drive.own_stop_text() == (
        "the drive ran its horizon out and stopped the axis itself (COMMAND_HORIZON_EXHAUSTED) "
        "at SYNC 4217; horizon commands refused since start: 2 overtaken, 3 discontinuous")
