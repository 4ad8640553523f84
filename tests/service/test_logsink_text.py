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
