"""State changes and faults to the JSON log, from the publisher thread (never the loop's).

Logged, one line each: every fault raised and cleared (the loop's Events, with the fault bits
and text), every Enable refused (with its reason: no drive answers, a fault), every change of an axis' mode as the telemetry shows it (disabled / enabled / fault,
with the exact cycle and loop time of the sample where it changed), and every change of the
drive's CiA 402 state seen when a telemetry batch or a status is published (so the walk
through READY_TO_SWITCH_ON and SWITCHED_ON, 1 cycle each, may show as one jump). At most
``LINES_PER_S`` lines a second; what is held back is counted and reported in the next line, so
a command flood cannot make logging block the publisher.
"""
from __future__ import annotations

import logging
import time
from collections.abc import Callable

from arcdrive.protocol.enums import DriveState, EventKind, MessageType, fault_names
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.streaming.outbox import Item

log = logging.getLogger("arcdrive.state")
LINES_PER_S = 50


def mode_of(flags: int) -> str:
    return "fault" if flags & F.FAULT else "enabled" if flags & F.ENABLED else "disabled"


class LogSink:
    def __init__(self, state_of: Callable[[str], DriveState]) -> None:
        self.state_of = state_of
        self._mode: dict[str, str] = {}
        self._state: dict[str, DriveState] = {}
        self._window_s, self._lines, self.suppressed = 0.0, 0, 0

    def _log(self, level: int, msg: str, **extra: object) -> None:
        now = time.monotonic()
        if now - self._window_s >= 1.0:
            self._window_s, self._lines = now, 0
        self._lines += 1
        if self._lines > LINES_PER_S:
            self.suppressed += 1
            return
        if self.suppressed:
            extra["suppressed_before"] = self.suppressed
            self.suppressed = 0
        log.log(level, msg, extra=extra)

    def deliver(self, item: Item, payload: bytes, seq: int) -> None:
        axis, msg = item.axis, item.message
        if item.kind == "events" and msg.kind in (EventKind.FAULT_RAISED, EventKind.FAULT_CLEARED):
            raised = msg.kind is EventKind.FAULT_RAISED
            self._log(logging.WARNING if raised else logging.INFO,
                      "fault raised" if raised else "fault cleared", axis=axis, t_s=msg.t_s,
                      faults=fault_names(msg.faults), text=msg.text)
        elif (item.kind == "events" and msg.kind is EventKind.COMMAND_REJECTED
              and msg.command is MessageType.ENABLE):
            # the one refusal an operator must see in the log: an axis that cannot be enabled
            # (no drive answers, a fault), not the routine refusals a client is told of
            self._log(logging.WARNING, "enable refused", axis=axis, t_s=msg.t_s,
                      reason=msg.reason.name, text=msg.text)
        elif item.kind == "telemetry":
            for s in msg.samples:
                mode = mode_of(s.flags)
                before = self._mode.get(axis)
                if mode != before:
                    self._mode[axis] = mode
                    self._log(logging.INFO, "axis mode", axis=axis, mode=mode,
                              mode_before=before, cycle=s.cycle, t_s=s.t_s)
        if item.kind in ("telemetry", "status"):
            state = msg.state if item.kind == "status" else self.state_of(axis)
            before = self._state.get(axis)
            if state is not before:
                self._state[axis] = state
                self._log(logging.INFO, "drive state", axis=axis, state=state.name,
                          state_before=before.name if before is not None else None)

    def close(self) -> None:
        pass
