"""A CiA 402 drive on CAN through python-can: the protocol's raw cyclic frames, no canopen PDO
machinery (too slow at 0.4 ms). ``send`` writes RPDO1 and then SYNC: the drive applies the
command at that SYNC and answers with TPDO1, which ``receive`` reads from the bus directly.
Any python-can interface works by name (socketcan, virtual, udp_multicast, ...).

With ``fd`` (the default) the link carries the split exchange in CAN FD frames
(``arcdrive.protocol.can.fd``): a horizon goes out as its changed elements, then SYNC, and
the drive's answer comes back as FB_HEAD and FB_SAMPLES frames, which ``receive`` puts
together. ``fd = false`` is for a classic CAN bus: u every SYNC. Answers the link refuses
(a TPDO1 or a split answer that does not decode, or of another frame layout) are counted
(``feedback_malformed``, ``feedback_incomplete``) and logged with why (``RefusalReport``), and
so is a receive the bus itself fails (``bus_errors``: udp_multicast fails one for any datagram
on its group that is no frame, SocketCAN for an error on the interface): the loop runs on, and
an axis whose bus stays down faults by its feedback watchdog."""
from __future__ import annotations

import logging
import time
from pathlib import Path

import can

from arcdrive.protocol.can import fd as fdp
from arcdrive.protocol.can import frames
from arcdrive.protocol.can.horizon import HorizonFrame
from arcdrive.protocol.errors import ConfigError, DecodeError, TransportError
from arcdrive.protocol.messages import DriveCommand, DriveFeedback, DriveHorizonFeedback
from arcdrive.runtime.refusal_report import RefusalReport
from arcdrive.service.drive.base import DriveLink


def open_bus(interface: str, channel: str, port: int | None = None, **extra) -> can.BusABC:
    kwargs = dict(extra)
    if port is not None:
        kwargs["port"] = port
    return can.Bus(interface=interface, channel=channel, **kwargs)


BUS_ERRORS_PER_RECEIVE = 8   # failed receives one receive reads past before it gives up
SYS_NET = Path("/sys/class/net")


def check_tx_queue(interface: str, channel: str, fd: bool, where: str,
                   sys_net: Path = SYS_NET) -> None:
    """SocketCAN holds the frames it cannot put on the bus yet in the interface's transmit
    queue (txqueuelen) and refuses the next at once, so a horizon sent whole and its SYNC must
    fit in it; ConfigError, naming the fix, when they cannot (Linux's default for CAN is 10)."""
    if interface != "socketcan" or not fd:
        return
    try:
        queue = int((sys_net / channel / "tx_queue_len").read_text())
    except (OSError, ValueError):
        return                                # no such interface: opening the bus says so
    need = fdp.WHOLE_FRAMES + 1
    if queue < need:
        raise ConfigError(f"{where}: {channel} has txqueuelen {queue}; a horizon sent whole is "
                          f"{need} frames with its SYNC, and SocketCAN refuses those beyond its "
                          f"queue: raise it (ip link set {channel} txqueuelen 1000), or set "
                          "fd = false for u every SYNC on classic CAN")


class CanDrive(DriveLink):
    name = "can"

    def __init__(self, interface: str, channel: str, node_id: int = 1, *,
                 port: int | None = None, bus: can.BusABC | None = None, fd: bool = True) -> None:
        self.node_id = node_id
        self._tpdo = frames.tpdo1_id(node_id)
        self._rpdo = frames.rpdo1_id(node_id)
        self.horizon = fd                     # the split exchange needs CAN FD frames
        self._ids = fdp.Ids(node_id)
        self._sender = fdp.HorizonSender()
        self._answers = fdp.AnswerReceiver(self._sender.exact_y)
        # no bus filters: python-can's recv(timeout=0) gives up on the first frame a filter
        # drops (udp_multicast loops our own RPDO/SYNC back), hiding a TPDO queued behind it
        self.bus = bus or open_bus(interface, channel, port, **({"fd": True} if fd else {}))
        self._sync = can.Message(arbitration_id=frames.SYNC_COB_ID, data=b"", is_extended_id=False)
        self.malformed = 0
        self.bus_errors = 0                   # receives the bus failed
        self.send_errors = 0                  # exchanges a frame of which the bus failed to take
        self._send_error: str | None = None
        self._tpdo_refused: str | None = None
        self._bus_error: str | None = None
        self.frames_sent = 0                  # every frame this link put on the bus
        self._closed = False
        self.refusals = RefusalReport(
            f"CAN {channel}: the answers of the drive at node {node_id}",
            lambda: {"TPDO1 malformed": self.malformed, "split answers malformed":
                     self._answers.malformed, "split answers incomplete": self._answers.incomplete,
                     "bus receive errors": self.bus_errors},
            lambda: self._answers.refused or self._tpdo_refused or self._bus_error,
            logging.getLogger("arcdrive.drive"))
        self._sends = RefusalReport(
            f"CAN {channel}: the frames to the drive at node {node_id}",
            lambda: {"exchanges cut short": self.send_errors}, lambda: self._send_error,
            logging.getLogger("arcdrive.drive"))

    @classmethod
    def parse_options(cls, t) -> dict:
        from arcdrive.service.config.schema import DriveConfig   # declared there, once
        from arcdrive.service.config.settings import declared, read_number
        keys = declared(DriveConfig)
        return dict(interface=t.text("interface", keys["interface"].default),
                    channel=t.text("channel", keys["channel"].default),
                    port=read_number(t, keys["port"]), node_id=read_number(t, keys["node_id"]),
                    fd=t.boolean("fd", keys["fd"].default))

    @classmethod
    def from_axis(cls, axis, *, session=None, plant=None) -> "CanDrive":
        d = axis.drive
        check_tx_queue(d.interface, d.channel, d.fd, f"axes.{axis.name}.drive")
        try:
            return cls(d.interface, d.channel, d.node_id, port=d.port, fd=d.fd)
        except (OSError, ValueError, ImportError, can.CanError) as err:
            raise TransportError(f"axes.{axis.name}.drive: cannot open CAN {d.interface}:"
                                 f"{d.channel}: {err}") from err

    def counters(self) -> dict[str, int]:
        return {**super().counters(),
                "feedback_malformed": self.malformed + self._answers.malformed,
                "feedback_incomplete": self._answers.incomplete, "bus_errors": self.bus_errors,
                "send_errors": self.send_errors,
                "horizons_sent_whole": self._sender.whole, "frames_sent": self.frames_sent}

    def send(self, command: DriveCommand | HorizonFrame) -> None:
        """The command's frames, then SYNC. A frame the bus fails to take (its transmit queue
        full, the interface down) ends this exchange there, counted (``send_errors``) and
        logged: the drive goes on as after a lost frame (the horizon it holds, or u; its own
        clock once the master is silent), and the next exchange sends again."""
        if type(command) is HorizonFrame:
            gains, head, elements = self._sender.frames(command)
            ids = self._ids
            out = [self._fd(ids.hz_gains, data) for data in gains]
            out.append(self._fd(ids.hz_head, head))
            out += [self._fd(ids.hz_elements, data) for data in elements]
        else:
            out = [can.Message(arbitration_id=self._rpdo, is_extended_id=False,
                               data=frames.encode_rpdo1(command))]
        out.append(self._sync)
        send = self.bus.send
        for k, msg in enumerate(out):
            try:
                send(msg)
            except can.CanError as err:
                self.frames_sent += k
                self.send_errors += 1
                self._send_error = f"{err}; {len(out) - k} of the exchange's {len(out)} " \
                                   "frames not sent"
                self._sends.check(time.monotonic())
                return
        self.frames_sent += len(out)

    @staticmethod
    def _fd(can_id: int, data: bytes) -> can.Message:
        return can.Message(arbitration_id=can_id, is_extended_id=False, data=data, is_fd=True,
                           bitrate_switch=True)

    def receive(self, timeout_s: float,
                seq: int | None = None) -> DriveFeedback | DriveHorizonFeedback | None:
        """The newest TPDO1 or split answer (with ``seq``: the TPDO1 echoing it), or None."""
        fb = self._receive(timeout_s, seq)
        self.refusals.check(time.monotonic())
        return fb

    def _receive(self, timeout_s: float,
                 seq: int | None) -> DriveFeedback | DriveHorizonFeedback | None:
        deadline = time.monotonic() + timeout_s
        newest, errors = None, 0
        while True:
            wait = max(deadline - time.monotonic(), 0.0)
            try:
                msg = self.bus.recv(timeout=wait if (seq is not None or newest is None) else 0.0)
            except can.CanOperationError as err:
                self.bus_errors += 1
                errors += 1
                cause = f" ({err.__cause__})" if err.__cause__ is not None else ""
                self._bus_error = f"{err}{cause}"
                if errors < BUS_ERRORS_PER_RECEIVE:
                    continue                  # a stray datagram: the answer may be behind it
                msg = None                    # the bus is down: nothing this time
            if msg is None:
                return newest if seq is None else None
            if msg.is_remote_frame:
                continue
            can_id = msg.arbitration_id
            if can_id == self._ids.fb_head or can_id == self._ids.fb_samples:
                fb = (self._answers.on_head(msg.data) if can_id == self._ids.fb_head
                      else self._answers.on_samples(msg.data))
                if fb is None:
                    continue
                self._sender.answered(fb.sync, fb.held)
            elif can_id != self._tpdo:
                continue
            else:
                try:
                    fb = frames.decode_tpdo1(msg.data)
                except DecodeError as err:
                    self.malformed += 1
                    self._tpdo_refused = str(err)
                    continue
                self._sender.whole_next = True    # a drive not split (new, or restarted)
            if seq is None:
                newest = fb
            elif fb.seq == seq:
                return fb

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.bus.shutdown()
            self.refusals.close()
            self._sends.close()
