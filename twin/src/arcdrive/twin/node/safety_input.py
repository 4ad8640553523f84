"""The drive's safety input: the twin subscribes to the axis's ``drive/safety`` key, where
clients put EmergencyStop, Stop and Disable as well as on the daemon's ``cmd/safety``, and
applies EmergencyStop and Disable to the drive the moment they arrive (``CyclicDrive.safety``).
Only the drive subscribes to that key, so neither a stalled daemon nor a flood of the daemon's
keys, its safety key included, reaches this receiver: zenoh routes a key's payloads only to its
subscribers, and every payload a receiver is given costs it a Python call (BENCHMARKS.md,
bench-flood). What the key carries can only take force away, so the input takes any well-formed
safety command; the daemon applies the same command to its own state when it reads it. The
zenoh node always has one; the CAN node has one when its config gives it a zenoh session
(``[node.can] safety_input``), as a drive on a fieldbus has its safe-torque-off input wired
apart from the bus.

A flood of this key itself cannot hide a stop from it: each payload is sorted on zenoh's
thread as it arrives, by its first byte only (``arcdrive.protocol.safety``). A well-formed
EmergencyStop is applied there and then, on zenoh's thread, with no other thread to wake
(with one, the drive's p99 under a flood of the other axis was 16.4–16.6 ms, against
5.8–6.2 ms so). Another
stop goes to the queue of its kind (the newest ``SAFETY_KEPT`` of each), anything else is
counted and dropped there, and the safety thread, woken by a stop, applies the strongest
well-formed one of those queued, and writes the records of the EmergencyStops applied.
So no number of other payloads can push a stop out, where a ring that held both (4,096
payloads) lost one stop in a hundred to a flood of 35,000 a second: zenoh hands a congested
link's backlog over in bursts of thousands. Each stop applied is logged as one JSON line with
the time it took effect (``safety_record``); one that changed nothing (the drive was in FAULT
already) is written at most every ``UNCHANGED_LOG_S``, the others counted skipped.
"""
from __future__ import annotations

import logging
import threading
import time
from collections import deque

import zenoh

from arcdrive.protocol import keys, safety
from arcdrive.protocol.enums import MessageType
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.safety_record import SafetyApplied

log = logging.getLogger("arcdrive.twin")
SAFETY_KEPT = 256       # stops of one kind queued for the safety thread; beyond, the oldest go
UNCHANGED_LOG_S = 0.1   # an EmergencyStop that found the drive in FAULT: one record this often
_ESTOP = bytes([int(MessageType.EMERGENCY_STOP)])


class SafetyInput:
    def __init__(self, session: zenoh.Session, axis: str, drive: VirtualDrive) -> None:
        self.drive = drive
        self._applied_queued = 0              # stops the safety thread applied that changed
        self._applied_at_once = 0             # EmergencyStops zenoh's thread applied that changed
        self.refused = 0                      # payloads on drive/safety that were not one
        self._skipped_queued = 0              # stops a stronger one of the same batch subsumed
        self._skipped_at_once = 0             # EmergencyStops that changed nothing, not recorded
        self._unchanged_logged_s = -UNCHANGED_LOG_S   # zenoh's thread: last one to be recorded
        self._stop = threading.Event()
        self._stops = safety.StopQueues(SAFETY_KEPT)
        self._estops: deque = deque()         # applied on zenoh's thread, to be recorded
        self._safety_wake = threading.Event()
        self._safety_sub = session.declare_subscriber(keys.key_drive_safety(axis),
                                                      self._on_safety)
        self._safety_thread = threading.Thread(target=self._safety_input, name="twin-safety",
                                               daemon=True)
        self._safety_thread.start()

    @property
    def applied(self) -> int:
        """Safety commands that changed the drive's state."""
        return self._applied_queued + self._applied_at_once

    @property
    def skipped(self) -> int:
        """Stops subsumed by a stronger one, and EmergencyStops that found the drive in FAULT
        and were not recorded (see above)."""
        return self._skipped_queued + self._skipped_at_once

    def _on_safety(self, sample: zenoh.Sample) -> None:
        """zenoh's thread: an EmergencyStop applied at once, anything else sorted on arrival;
        a stop wakes the safety thread."""
        data = sample.payload.to_bytes()
        if data[:1] == _ESTOP:
            command = safety.decode_stop(data)
            if command is not None:
                changed = self.drive.safety(command.kind)
                t_s = time.monotonic()
                if changed:
                    self._applied_at_once += 1
                elif t_s - self._unchanged_logged_s < UNCHANGED_LOG_S \
                        or len(self._estops) >= SAFETY_KEPT:
                    self._skipped_at_once += 1    # the drive was in FAULT already
                    return
                else:
                    self._unchanged_logged_s = t_s
                self._estops.append((command, self.drive.state.name, t_s))
                self._safety_wake.set()
                return
        if self._stops.offer(data):
            self._safety_wake.set()

    def _record_estops(self) -> None:
        """The records of the EmergencyStops zenoh's thread applied (see above)."""
        while True:
            try:
                command, state, t_s = self._estops.popleft()
            except IndexError:
                return
            log.warning("%s", SafetyApplied(command.kind.name, command.seq, command.session_id,
                                            state, t_s).line())

    def _safety_input(self) -> None:
        """Woken by a stop; at each wake the strongest stop queued goes to the drive."""
        counted = 0
        while not self._stop.is_set():
            self._safety_wake.wait(0.5)
            self._safety_wake.clear()         # before taking: a stop after it wakes us again
            self._record_estops()
            arrived = self._stops.arrived
            stops = self._stops.take()        # taken after the count: none is counted twice
            self.refused += arrived - counted - len(stops)
            counted = arrived
            batch = safety.strongest(stops)
            self.refused += batch.refused
            self._skipped_queued += batch.skipped
            command = batch.strongest
            if command is None:
                continue
            changed = self.drive.safety(command.kind)
            t_s = time.monotonic()
            if changed:
                self._applied_queued += 1
            if changed or command.kind is MessageType.EMERGENCY_STOP:
                log.warning("%s", SafetyApplied(command.kind.name, command.seq, command.session_id,
                                                self.drive.state.name, t_s).line())

    def close(self) -> None:
        self._stop.set()
        self._safety_wake.set()
        try:
            self._safety_sub.undeclare()
        except zenoh.ZError:
            pass
        self._safety_thread.join(2.0)
