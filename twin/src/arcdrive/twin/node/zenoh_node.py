"""The twin on zenoh: DriveCommand in on ``arcdrive/<axis>/drive/command``, DriveFeedback out
on ``…/drive/feedback``.

Every command is the master's SYNC: the drive steps, latches and answers at once, with no
clock of its own (``arcdrive.protocol.can.cyclic``: synchronous or lockstep, as the master's
controlword asks). The plant's time is the master's grid, so a pause of either process never
slows the stage's clock.

The drive's safety input is the axis's ``drive/safety`` key, which only the drive takes
(``safety_input.SafetyInput``), so a stalled daemon or a flood of the daemon's keys
cannot delay a stop. A command that does not decode, or is no drive command, is counted and
logged with why (``RefusalReport``).
"""
from __future__ import annotations

import logging
import threading
import time
from collections.abc import Mapping
from typing import Any

import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.runtime.refusal_report import RefusalReport
from arcdrive.protocol.errors import DecodeError
from arcdrive.runtime import zenoh_session
from arcdrive.protocol.can.horizon import Element
from arcdrive.protocol.messages import DriveCommand, DriveHorizon
from arcdrive.twin.node.claim import DriveClaim
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.failure import NodeFailure
from arcdrive.twin.node.safety_input import SafetyInput
from arcdrive.twin.node.silence import SilenceWatch

log = logging.getLogger("arcdrive.twin")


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
        self.refused: str | None = None       # why the last command was
        # before the receive thread starts: it reports as it serves
        self.refusals = RefusalReport(f"axis {axis}: the drive", lambda: {
            "commands malformed": self.malformed}, lambda: self.refused, log)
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
        self._failure = NodeFailure(f"axis {axis}: the twin", drive, self._io, self._stop)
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
        self.safety = SafetyInput(session, axis, drive)

    @property
    def failure(self) -> str | None:
        """Why the node serves no more (its receive thread ended on an error), or None."""
        return self._failure.reason

    def _serve(self) -> None:
        try:
            self._serve_commands()
        except Exception as err:  # noqa: BLE001 - any: a dead thread would answer nothing
            self._failure.fail("the receive thread", err)

    def _serve_commands(self) -> None:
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
        self.refusals.check(time.monotonic())
        if newest is None:
            return
        gap_s = self._silence.spoke()
        with self._io:
            if self._stop.is_set():
                return
            before = self.drive.drive_faults
            fb = self.drive.sync()
            if self.drive.drive_faults & ~before:
                log.warning("%s; %.1f ms since the daemon's previous command, %d commands "
                            "in this batch, the newest for SYNC %s", self.drive.own_stop_text(),
                            gap_s * 1e3, len(samples),
                            newest[0].sync if hasattr(newest[0], "sync") else "-")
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
        except DecodeError as err:
            self.malformed += 1
            self.refused = str(err)
            return None
        if type(msg) is not DriveCommand:
            self.malformed += 1
            self.refused = f"a {type(msg).__name__} on the drive's command key, where " \
                           "DriveCommand or DriveHorizon is accepted"
            return None
        return msg, None

    def close(self) -> None:
        self._stop.set()
        self.safety.close()
        with self._io:      # waits out a put in flight; later commands see _stop and return
            pass
        try:
            self._sub.undeclare()
        except zenoh.ZError:
            pass
        self._thread.join(2.0)
        self._silence.join(2.0)
        try:
            self._pub.undeclare()
        except zenoh.ZError:
            pass
        self._claim.close()
        self.refusals.close()

    def __enter__(self) -> "ZenohTwinNode":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
