"""The twin as a virtual CiA 402 drive on a CAN bus (any python-can interface).

canopen's LocalNode with the protocol's EDS serves SDO (the state, the position and the last
command are live objects) and NMT; the cyclic path is the protocol's raw frames, handled on
canopen's notifier thread in bus order: RPDO1 stores the command (controlword → state machine),
SYNC applies the stored command for one sample and answers with TPDO1. With ``realtime`` a
SYNC that comes late (the master skipped deadlines) first holds the command for the samples
that elapsed, as a physical drive would; without it every SYNC is exactly one T_s (lockstep).
"""
from __future__ import annotations

import struct

import can
import canopen

from arcdrive.protocol.can import frames
from arcdrive.protocol.can.files import eds_path
from arcdrive.protocol.errors import DecodeError
from arcdrive.twin.node.drive import VirtualDrive

MAX_CATCH_UP = 50   # realtime: samples held through lost SYNCs, at most

_LIVE = {  # object → (struct format, value getter)
    0x6040: ("<H", lambda d: d.controlword),
    0x6041: ("<H", lambda d: d.statusword()),
    0x6064: ("<i", lambda d: d.position_counts),
    0x2100: ("<i", lambda d: round(d.u_V * 1e6)),
    0x2101: ("<H", lambda d: d.seq),
    0x2102: ("<H", lambda d: d.seq),
}


class CanTwinNode:
    def __init__(self, bus: can.BusABC, drive: VirtualDrive, node_id: int = 1,
                 realtime: bool = False) -> None:
        self.drive, self.node_id, self.realtime = drive, node_id, realtime
        self._last_sync_s: float | None = None
        self.malformed = 0
        self.syncs = 0
        self._rpdo, self._tpdo = frames.rpdo1_id(node_id), frames.tpdo1_id(node_id)
        self.network = canopen.Network(bus)
        self.local = canopen.LocalNode(node_id, str(eds_path()))
        self.local.add_read_callback(self._read)
        self.network.add_node(self.local)
        self.network.subscribe(frames.SYNC_COB_ID, self._on_sync)
        self.network.subscribe(self._rpdo, self._on_rpdo)
        self.network.connect()        # bus given: only starts the notifier thread

    def _read(self, index: int, subindex: int, od) -> int | None:
        live = _LIVE.get(index)
        return live[1](self.drive) if live is not None else None

    def _on_rpdo(self, can_id: int, data: bytearray, timestamp: float) -> None:
        try:
            self.drive.command(frames.decode_rpdo1(data))
        except DecodeError:
            self.malformed += 1

    def _on_sync(self, can_id: int, data: bytearray, timestamp: float) -> None:
        fb = self.drive.sample()
        if self.realtime:                 # a real drive holds the command through lost SYNCs
            # the frame's own timestamp: the master's spacing, not our processing delay
            period = self.drive.stage.sample_period_s
            if self._last_sync_s is not None:
                for _ in range(min(round((timestamp - self._last_sync_s) / period) - 1,
                                   MAX_CATCH_UP)):
                    fb = self.drive.sample()
            self._last_sync_s = timestamp
        self.syncs += 1
        self.network.send_message(self._tpdo, frames.encode_tpdo1(fb))

    def close(self) -> None:
        self.network.disconnect()

    def __enter__(self) -> "CanTwinNode":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def sdo_value(raw: bytes, index: int) -> int:
    """Decode an SDO upload of one of the live objects (tests, tools)."""
    return struct.unpack(_LIVE[index][0], raw)[0]
