"""The daemon's JSON log names faults as a person reads them (the enum's names), not Python's
``<Fault.X: 1>``."""
import logging

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import DriveState, EventKind, Fault
from arcdrive.service.streaming.logsink import LogSink
from arcdrive.service.streaming.outbox import Item


def test_a_raised_fault_is_logged_by_name(caplog):
    sink = LogSink(lambda axis: DriveState.FAULT)
    event = m.Event(1.2, EventKind.FAULT_RAISED, faults=Fault.FEEDBACK_WATCHDOG | Fault.DRIVE_FAULT,
                    text="no drive feedback for 52.0 ms")
    with caplog.at_level(logging.INFO, logger="arcdrive.state"):
        sink.deliver(Item("events", "x", event), b"", 0)
    [rec] = [r for r in caplog.records if r.getMessage() == "fault raised"]
    assert rec.faults == "FEEDBACK_WATCHDOG, DRIVE_FAULT" and rec.t_s == 1.2 and rec.axis == "x"


def test_an_enable_refused_is_logged_with_its_reason_and_other_refusals_are_not(caplog):
    from arcdrive.protocol.enums import MessageType, Reason
    sink = LogSink(lambda axis: DriveState.NOT_READY)
    refused = m.Event(0.3, EventKind.COMMAND_REJECTED, Reason.NOT_ALLOWED_IN_STATE,
                      command=MessageType.ENABLE, command_seq=4,
                      text="no drive has answered on axis 'x' since the daemon started")
    busy = m.Event(0.4, EventKind.COMMAND_REJECTED, Reason.BUSY, command=MessageType.MOVE)
    with caplog.at_level(logging.INFO, logger="arcdrive.state"):
        sink.deliver(Item("events", "x", refused), b"", 0)
        sink.deliver(Item("events", "x", busy), b"", 0)
    [rec] = [r for r in caplog.records if r.getMessage() == "enable refused"]
    assert rec.levelname == "WARNING" and rec.reason == "NOT_ALLOWED_IN_STATE"
    assert "no drive has answered" in rec.text and len(caplog.records) == 1
