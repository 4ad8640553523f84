"""The twin as a virtual CiA 402 drive on a CAN bus (any python-can interface).

canopen's LocalNode with the protocol's EDS serves SDO (the state, the position and the last
command are live objects) and NMT; the cyclic path is the protocol's raw frames, handled on
canopen's notifier thread in bus order: RPDO1 stores the command (controlword → state machine),
SYNC steps the stage, latches the position and answers with TPDO1, in the cycle semantics the
master's controlword asks for (``arcdrive.protocol.can.cyclic``: synchronous, the plant
following the master's grid, or lockstep).

The split exchange comes as CAN FD frames (``arcdrive.protocol.can.fd``): HZ_GAINS, HZ_HEAD
and HZ_ELEMENTS put a horizon together, which the next SYNC loads before it runs; the answer
goes back as FB_HEAD and FB_SAMPLES. While the master sends no SYNC the drive runs on by
itself (``SilenceWatch``), as over zenoh. With a zenoh session (``[node.can] safety_input``)
the drive also takes its axis's drive/safety key itself, as over zenoh (``SafetyInput``): the
stand-in for a safety input wired to the drive, which no stalled master delays. Frames the
drive refuses (malformed, a horizon left incomplete or unfilled) and receives the bus fails
(a datagram on udp_multicast's group that is no frame) are counted and logged with the last
one's reason (``RefusalReport``); a bus whose receives keep failing, or a SYNC whose handling
raises, fails the node (``NodeFailure``).
"""
from __future__ import annotations

import logging
import threading
import time

import can
import canopen
import zenoh

from arcdrive.protocol.can import fd, frames
from arcdrive.protocol.can.files import eds_path
from arcdrive.runtime.refusal_report import RefusalReport
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.messages import DriveHorizonFeedback
from arcdrive.protocol.messages.horizon import BACKFILL_MAX
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.failure import NodeFailure
from arcdrive.twin.node.safety_input import SafetyInput
from arcdrive.twin.node.silence import SilenceWatch

log = logging.getLogger("arcdrive.twin")
BACKFILL_FRAMES = -(-BACKFILL_MAX // fd.SAMPLES_PER_FRAME)   # FB_SAMPLES frames at most
BUS_DOWN_S = 0.5        # the bus's receives failing this long, no frame between: the bus is down
BUS_RETRY_S = 1e-3      # between two failed receives in a row

_LIVE = {  # object → (struct format, value getter)
    0x6040: ("<H", lambda d: d.controlword),
    0x6041: ("<H", lambda d: d.statusword()),
    0x6064: ("<i", lambda d: d.position_counts),
    0x2100: ("<i", lambda d: round(d.u_V * 1e6)),
    0x2101: ("<H", lambda d: d.seq),
    0x2102: ("<H", lambda d: d.seq),
}


class CanTwinNode:
    def __init__(self, bus: can.BusABC, drive: VirtualDrive, node_id: int = 1, *,
                 safety: zenoh.Session | None = None, axis: str = "x") -> None:
        """``safety``: a zenoh session on which the drive takes its axis's ``drive/safety`` key
        itself (``SafetyInput``), apart from the bus."""
        self.drive, self.node_id = drive, node_id
        self.malformed = 0
        self._rpdo, self._tpdo = frames.rpdo1_id(node_id), frames.tpdo1_id(node_id)
        self._ids = fd.Ids(node_id)
        self.horizons = fd.HorizonReceiver()
        self._rpdo_refused: str | None = None
        self._stop = threading.Event()
        self._io = threading.Lock()           # an answer, or the drive running on by itself
        self.network = canopen.Network(bus)
        self.local = canopen.LocalNode(node_id, str(eds_path()))
        self.local.add_read_callback(self._read)
        self.network.add_node(self.local)
        self._silence = SilenceWatch(drive, self._io, self._stop)   # before the first SYNC
        self._failure = NodeFailure(f"axis {axis}: the drive at node {node_id}", drive, self._io,
                                    self._stop)
        self._bus = _BusWatch(self._failure, self.network)
        self.network.listeners.append(self._bus)      # before connect() hands them on
        # before any callback can run: the notifier thread starts with connect() below
        self.refusals = RefusalReport(f"axis {axis}: the drive at node {node_id}", self._refused,
                                      self._why, log)
        self.network.subscribe(frames.SYNC_COB_ID, self._on_sync)
        self.network.subscribe(self._rpdo, self._on_rpdo)
        self.network.subscribe(self._ids.hz_head, lambda i, d, t: self.horizons.on_head(d))
        self.network.subscribe(self._ids.hz_elements, lambda i, d, t: self.horizons.on_elements(d))
        self.network.subscribe(self._ids.hz_gains, lambda i, d, t: self.horizons.on_gains(d))
        self.network.connect()        # bus given: only starts the notifier thread
        self.safety = SafetyInput(safety, axis, drive) if safety is not None else None

    @property
    def bus_errors(self) -> int:
        """Receives the bus failed (each counted, the node read on)."""
        return self._bus.errors

    @property
    def failure(self) -> str | None:
        """Why the node serves no more (its bus failed, a SYNC's handling raised), or None."""
        return self._failure.reason

    def _refused(self) -> dict[str, int]:
        h = self.horizons
        return {"RPDO1 malformed": self.malformed, "split frames malformed": h.malformed,
                "horizons incomplete": h.incomplete, "horizons unfilled": h.unfilled,
                "bus receive errors": self._bus.errors}

    def _why(self) -> str | None:
        return self.horizons.refused or self._rpdo_refused or self._bus.last

    def _read(self, index: int, subindex: int, od) -> int | None:
        live = _LIVE.get(index)
        return live[1](self.drive) if live is not None else None

    def _on_rpdo(self, can_id: int, data: bytearray, timestamp: float) -> None:
        try:
            cmd = frames.decode_rpdo1(data)
        except DecodeError as err:
            self.malformed += 1
            self._rpdo_refused = str(err)
            return
        try:
            self.drive.command(cmd)
        except Exception as err:  # noqa: BLE001 - canopen would log one line and go on
            self._failure.fail("RPDO1's handling", err)

    def _on_sync(self, can_id: int, data: bytearray, timestamp: float) -> None:
        if self._stop.is_set():
            return
        try:
            self._sync()
        except Exception as err:  # noqa: BLE001 - canopen would log one line and go on
            self._failure.fail("a SYNC's handling", err)

    def _sync(self) -> None:
        horizon = self.horizons.take()
        if horizon is not None:
            self.drive.command(*horizon)
        # a split drive whose horizon did not come whole runs nothing at this SYNC: it answers
        # what it holds, and the next horizon (or its own clock) runs the time since
        holding = horizon is None and self.drive.split and not self.drive.pending
        if not holding:
            self._silence.spoke()
        with self._io:
            if self._stop.is_set():
                return
            before = self.drive.drive_faults
            fb = self.drive.feedback() if holding else self.drive.sync()
            if self.drive.drive_faults & ~before:
                log.warning("%s", self.drive.own_stop_text())
            if type(fb) is DriveHorizonFeedback:
                bus = self.network.bus
                ids = (self._ids.fb_head,) + (self._ids.fb_samples,) * BACKFILL_FRAMES
                for can_id, out in zip(ids, fd.answer_frames(fb)):
                    bus.send(can.Message(arbitration_id=can_id, is_extended_id=False, data=out,
                                         is_fd=True, bitrate_switch=True))
            else:
                self.network.send_message(self._tpdo, frames.encode_tpdo1(fb))
            self.drive.prepare()          # the next sample's integration, off the answer's path
        self.refusals.check(time.monotonic())

    def close(self) -> None:
        self._stop.set()
        if self.safety is not None:
            self.safety.close()
        with self._io:
            pass
        self._silence.join(2.0)
        try:
            self.network.disconnect()
        except Exception:             # canopen raises again what ended its notifier's thread,
            if self._failure.reason is None:   # which the node failed with already
                raise
        self.refusals.close()

    def __enter__(self) -> "CanTwinNode":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _BusWatch(can.Listener):
    """python-can hands each receive its notifier's thread fails to every listener's
    ``on_error`` (udp_multicast fails one for any datagram on its group that is no frame,
    SocketCAN for an error on the interface). Each is counted, with its reason, and the node
    reads on; receives that fail for ``BUS_DOWN_S`` with no frame between fail the node."""

    def __init__(self, failure: NodeFailure, network: canopen.Network) -> None:
        self._failure, self._network = failure, network
        self.errors = 0
        self.last: str | None = None
        self._since: float | None = None      # the first error since the last frame

    def on_message_received(self, msg: can.Message) -> None:
        self._since = None

    def on_error(self, exc: Exception) -> None:
        self.errors += 1
        cause = f" ({exc.__cause__})" if exc.__cause__ is not None else ""
        self.last = f"{exc}{cause}"
        now = time.monotonic()
        if self._since is None:
            self._since = now
        elif now - self._since >= BUS_DOWN_S:
            self._failure.fail(f"the bus (its receives failing for {BUS_DOWN_S:g} s)", exc)
            return
        else:
            time.sleep(BUS_RETRY_S)           # a bus that fails every receive does not spin
        notifier = self._network.notifier     # python-can keeps it, and canopen raises it
        if notifier is not None and notifier.exception is exc:   # again at its next send
            notifier.exception = None
