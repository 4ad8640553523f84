"""A CiA 402 drive on CAN through python-can: the protocol's raw cyclic frames, no canopen PDO
machinery (too slow at 0.4 ms). ``send`` writes RPDO1 and then SYNC: the drive applies the
command at that SYNC and answers with TPDO1, which ``receive`` reads from the bus directly.
Any python-can interface works by name (socketcan, virtual, udp_multicast, ...)."""
from __future__ import annotations

import time

import can

from arcdrive.protocol.can import frames
from arcdrive.protocol.errors import DecodeError, TransportError
from arcdrive.protocol.messages import DriveCommand, DriveFeedback
from arcdrive.service.drive.base import DriveLink


def open_bus(interface: str, channel: str, port: int | None = None, **extra) -> can.BusABC:
    kwargs = dict(extra)
    if port is not None:
        kwargs["port"] = port
    return can.Bus(interface=interface, channel=channel, **kwargs)


class CanDrive(DriveLink):
    name = "can"

    def __init__(self, interface: str, channel: str, node_id: int = 1, *,
                 port: int | None = None, bus: can.BusABC | None = None) -> None:
        self.node_id = node_id
        self._tpdo = frames.tpdo1_id(node_id)
        self._rpdo = frames.rpdo1_id(node_id)
        # no bus filters: python-can's recv(timeout=0) gives up on the first frame a filter
        # drops (udp_multicast loops our own RPDO/SYNC back), hiding a TPDO queued behind it
        self.bus = bus or open_bus(interface, channel, port)
        self._sync = can.Message(arbitration_id=frames.SYNC_COB_ID, data=b"", is_extended_id=False)
        self.malformed = 0
        self._closed = False

    @classmethod
    def parse_options(cls, t) -> dict:
        from arcdrive.service.config.schema import DriveConfig   # declared there, once
        from arcdrive.service.config.settings import declared, read_number
        keys = declared(DriveConfig)
        return dict(interface=t.text("interface", keys["interface"].default),
                    channel=t.text("channel", keys["channel"].default),
                    port=read_number(t, keys["port"]), node_id=read_number(t, keys["node_id"]))

    @classmethod
    def from_axis(cls, axis, *, session=None, plant=None) -> "CanDrive":
        d = axis.drive
        try:
            return cls(d.interface, d.channel, d.node_id, port=d.port)
        except (OSError, ValueError, ImportError, can.CanError) as err:
            raise TransportError(f"axes.{axis.name}.drive: cannot open CAN {d.interface}:"
                                 f"{d.channel}: {err}") from err

    def send(self, command: DriveCommand) -> None:
        try:
            self.bus.send(can.Message(arbitration_id=self._rpdo, is_extended_id=False,
                                      data=frames.encode_rpdo1(command)))
            self.bus.send(self._sync)
        except can.CanError as err:
            raise TransportError(f"CAN send failed: {err}") from err

    def receive(self, timeout_s: float, seq: int | None = None) -> DriveFeedback | None:
        """The newest TPDO1 (with ``seq``: the one echoing it), or None."""
        deadline = time.monotonic() + timeout_s
        newest = None
        while True:
            wait = max(deadline - time.monotonic(), 0.0)
            msg = self.bus.recv(timeout=wait if (seq is not None or newest is None) else 0.0)
            if msg is None:
                return newest if seq is None else None
            if msg.arbitration_id != self._tpdo or msg.is_remote_frame:
                continue
            try:
                fb = frames.decode_tpdo1(msg.data)
            except DecodeError:
                self.malformed += 1
                continue
            if seq is None:
                newest = fb
            elif fb.seq == seq:
                return fb

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.bus.shutdown()
