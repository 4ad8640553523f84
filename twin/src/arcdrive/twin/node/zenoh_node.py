"""The twin on zenoh: DriveCommand in on ``arcdrive/<axis>/drive/command``, DriveFeedback out
on ``…/drive/feedback``.

Every command is the master's SYNC: the drive steps, latches and answers at once, with no
clock of its own (``arcdrive.protocol.can.cyclic``: synchronous or lockstep, as the master's
controlword asks). The plant's time is the master's grid, so a pause of either process never
slows the stage's clock.

The drive's safety input: the node also subscribes to the axis's ``cmd/safety`` key itself and
applies EmergencyStop and Disable to the drive the moment they arrive (``CyclicDrive.safety``),
so a stalled daemon or a flood of the daemon's keys cannot delay them. What that key carries
can only take force away, so the node takes any well-formed safety command; the daemon
applies the same command to its own state when it reads it.

A flood of the safety key cannot hide a stop from it: each payload is sorted on zenoh's thread
as it arrives, by its first byte only (``arcdrive.protocol.safety``). A well-formed
EmergencyStop is applied there and then, on zenoh's thread, with no other thread to wake
(with one, the drive's p99 under a flood of the other axis was 16.4–16.6 ms, against
5.8–6.2 ms so; under a flood of this key itself the Python call per flooded payload ahead of
the stop is the tail either way: BENCHMARKS.md, bench-flood). Another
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
from collections.abc import Mapping
from typing import Any

import zenoh

from arcdrive.protocol import codec, keys, safety
from arcdrive.protocol.enums import MessageType
from arcdrive.protocol.errors import DecodeError
from arcdrive.runtime import zenoh_session
from arcdrive.protocol.can.horizon import Element
from arcdrive.protocol.messages import DriveCommand, DriveHorizon
from arcdrive.twin.node.claim import DriveClaim
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.safety_record import SafetyApplied
from arcdrive.twin.node.silence import SilenceWatch

log = logging.getLogger("arcdrive.twin")
SAFETY_KEPT = 256       # stops of one kind queued for the safety thread; beyond, the oldest go
UNCHANGED_LOG_S = 0.1   # an EmergencyStop that found the drive in FAULT: one record this often
_ESTOP = bytes([int(MessageType.EMERGENCY_STOP)])


def zenoh_config(settings: Mapping[str, Any], config_file: str | None = None, *,
                 allow_insecure: bool = False, where: str = "node.zenoh") -> zenoh.Config:
    """``config_file`` (JSON5) as the base, ``settings`` (``zenoh_settings``) over it, then the
    exposure check on the merged result (ConfigError, or warnings that are logged)."""
    return zenoh_session.zenoh_config(settings, config_file, where=where,
                                      allow_insecure=allow_insecure, log=log)


def open_session(settings: Mapping[str, Any], config_file: str | None = None, *,
                 allow_insecure: bool = False, axis: str = "x") -> zenoh.Session:
    """An open session; TransportError if it cannot connect within connect/timeout_ms."""
    conf = zenoh_config(settings, config_file, allow_insecure=allow_insecure)
    return zenoh_session.open_session(
        conf, what=f"twin {axis}: zenoh session did not open (connect "
                   f"{zenoh_session.endpoints(conf, 'connect')})",
        hint="check the endpoints, the router and the credentials of node.zenoh.config_file")


class ZenohTwinNode:
    def __init__(self, session: zenoh.Session, axis: str, drive: VirtualDrive) -> None:
        self.drive = drive
        self.malformed = 0
        self._applied_queued = 0              # stops the safety thread applied that changed
        self._applied_at_once = 0             # EmergencyStops zenoh's thread applied that changed
        self.safety_refused = 0               # payloads on the safety key that were not one
        self._skipped_queued = 0              # stops a stronger one of the same batch subsumed
        self._skipped_at_once = 0             # EmergencyStops that changed nothing, not recorded
        self._unchanged_logged_s = -UNCHANGED_LOG_S   # zenoh's thread: last one to be recorded
        self._seq = 0
        self._stop = threading.Event()
        # one drive per axis: refused here, before anything answers the daemon,
        # when another drive's token is in sight
        self._claim = DriveClaim(session, axis)
        # held while the receive thread publishes, so close() never undeclares the
        # publisher under a put in flight (zenoh-python raises "Already borrowed" then)
        self._io = threading.Lock()
        self._pub = session.declare_publisher(keys.key_drive_feedback(axis), express=True,
                                              priority=zenoh.Priority.REAL_TIME)
        self._silence = SilenceWatch(drive, self._io, self._stop)   # before the receive thread
        # a blocking receive thread, not a callback: no GIL is held while waiting, and each
        # command is answered from the thread that took it
        self._sub = session.declare_subscriber(keys.key_drive_command(axis),
                                               zenoh.handlers.FifoChannel(256))
        # read from the channel itself, not through the subscriber: a blocked recv() borrows
        # what it is called on, and undeclaring the subscriber (close) must not wait for it;
        # undeclaring closes the channel, which ends the blocked recv()
        self._rx = self._sub.handler
        self._thread = threading.Thread(target=self._serve, name="twin-sync", daemon=True)
        self._thread.start()
        self._stops = safety.StopQueues(SAFETY_KEPT)
        self._estops: deque = deque()         # applied on zenoh's thread, to be recorded
        self._safety_wake = threading.Event()
        self._safety_sub = session.declare_subscriber(keys.key_cmd_safety(axis),
                                                      self._on_safety)
        self._safety_thread = threading.Thread(target=self._safety_input, name="twin-safety",
                                               daemon=True)
        self._safety_thread.start()

    @property
    def safety_applied(self) -> int:
        """Safety commands that changed the drive's state."""
        return self._applied_queued + self._applied_at_once

    @property
    def safety_skipped(self) -> int:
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
            self.safety_refused += arrived - counted - len(stops)
            counted = arrived
            batch = safety.strongest(stops)
            self.safety_refused += batch.refused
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

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                batch = [self._rx.recv()]
            except (zenoh.ZError, StopIteration):
                return                        # the channel closed: the node is closing
            except RuntimeError as err:       # seen once under load: "Already mutably
                if self._stop.is_set():       # borrowed"; a dead thread would leave a twin
                    return                    # that never answers again
                log.warning("twin receive: %s; receiving again", err)
                time.sleep(1e-4)
                continue
            while (more := self._next_queued()) is not None:   # the twin fell behind
                batch.append(more)
            self._on_commands(batch)

    def _next_queued(self) -> zenoh.Sample | None:
        try:
            return self._rx.try_recv()
        except RuntimeError as err:           # as above: what is queued waits for recv()
            log.warning("twin receive: %s", err)
            return None

    def _on_commands(self, samples: list) -> None:
        """Every controlword in order, then one SYNC, the newest, answered: the older ones are
        late already, and the plant steps the grid time up to the newest anyway."""
        newest = None
        for sample in samples:
            taken = self._decode(sample)
            if taken is not None:
                self.drive.command(*taken)
                newest = taken
        if newest is None:
            return
        gap_s = self._silence.spoke()
        with self._io:
            if self._stop.is_set():
                return
            before = self.drive.drive_faults
            fb = self.drive.sync()
            if self.drive.drive_faults & ~before:
                law = self.drive.law
                log.warning("the drive ran its horizon out and stopped the axis itself "
                            "(COMMAND_HORIZON_EXHAUSTED) at SYNC %s: %.1f ms since the "
                            "daemon's previous command, %d commands in this batch, the newest "
                            "for SYNC %s; commands refused: %d overtaken, %d discontinuous",
                            self.drive.grid, gap_s * 1e3, len(samples), newest[0].sync
                            if hasattr(newest[0], "sync") else "-", law.overtaken if law else 0,
                            law.discontinuous if law else 0)
            self._seq = (self._seq + 1) & 0xFFFF_FFFF
            self._pub.put(codec.encode(fb, self._seq), attachment=self._claim.attachment)
            self.drive.prepare()          # the next sample's integration, off the answer's path

    def _decode(self, sample: zenoh.Sample) -> tuple[DriveCommand | DriveHorizon, list | None] | None:
        """The command, and a horizon's elements as the drive holds them (decoded as columns,
        no element objects: ``fastpath.RealItemsArray.columns``)."""
        data = sample.payload.to_bytes()
        taken = codec.horizon_columns(data)
        if taken is not None:
            msg, columns = taken
            return msg, list(map(Element, *columns))
        try:
            msg = codec.decode(data).message
        except DecodeError:
            self.malformed += 1
            return None
        if type(msg) is not DriveCommand:
            self.malformed += 1
            return None
        return msg, None

    def close(self) -> None:
        self._stop.set()
        self._safety_wake.set()
        with self._io:      # waits out a put in flight; later commands see _stop and return
            pass
        for sub in (self._sub, self._safety_sub):
            try:
                sub.undeclare()
            except zenoh.ZError:
                pass
        self._thread.join(2.0)
        self._safety_thread.join(2.0)
        self._silence.join(2.0)
        try:
            self._pub.undeclare()
        except zenoh.ZError:
            pass
        self._claim.close()

    def __enter__(self) -> "ZenohTwinNode":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
