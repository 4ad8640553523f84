"""A drive that refuses frames or commands says so in its log, with why: the first refusal at
once, then at most every 10 s with what came since, the totals at close; over CAN (a bad
split frame, a bad RPDO1) and over zenoh (a payload that does not decode, a message that is
no drive command)."""
from __future__ import annotations

import logging
import time

import can
import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol import messages as m
from arcdrive.protocol.can import fd, frames
from arcdrive.twin import Stage
from arcdrive.twin.node.can_node import CanTwinNode
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.refusals import RefusalReport
from arcdrive.twin.node.zenoh_node import ZenohTwinNode

from helpers import zconf
from netports import free_port


def _until(cond, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.01)
    return cond()


def _warnings(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records
            if r.name == "arcdrive.twin" and r.levelno == logging.WARNING]


def test_the_first_refusal_is_logged_at_once_then_what_came_since_every_10_s(caplog):
    counts = {"a": 0, "b": 0}
    why = ["nothing yet"]
    report = RefusalReport("axis x: the drive", lambda: dict(counts), lambda: why[0])
    caplog.set_level(logging.INFO, logger="arcdrive.twin")
    report.check(100.0)
    assert _warnings(caplog) == []                       # nothing refused, nothing said
    counts["a"], why[0] = 2, "HZ_HEAD frame has 20 data bytes"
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
    report = RefusalReport("axis x: the drive", lambda: {"a": 0}, lambda: None)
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
            assert _until(lambda: _warnings(caplog), 5.0)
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
            assert _until(lambda: pub.put(codec.encode(m.Enable(), 1)) or node.malformed, 5.0)
            assert _warnings(caplog)[0].startswith(
                "axis x: the drive refused: commands malformed ")
            assert _warnings(caplog)[0].endswith(
                "the last: a Enable on the drive's command key, where DriveCommand or "
                "DriveHorizon is accepted")
        assert caplog.records[-1].getMessage().startswith(
            "axis x: the drive refused while serving: commands malformed ")
