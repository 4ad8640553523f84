"""The twin as a virtual CiA 402 drive on a CAN bus (any python-can interface).

canopen's LocalNode with the protocol's EDS serves SDO (the state, the position and the last
command are live objects) and NMT; the cyclic path is the protocol's raw frames, handled on
canopen's notifier thread in bus order: RPDO1 stores the command (controlword → state machine),
SYNC steps the stage, latches the position and answers with TPDO1, in the cycle semantics the
master's controlword asks for (``arcdrive.protocol.can.cyclic``: synchronous, the plant
following the master's grid, or lockstep).
"""
from __future__ import annotations


import can
import canopen

from arcdrive.protocol.can import frames
from arcdrive.protocol.can.files import eds_path
from arcdrive.protocol.errors import DecodeError
from arcdrive.twin.node.drive import VirtualDrive

_LIVE = {  # object → (struct format, value getter)
    0x6040: ("<H", lambda d: d.controlword),
    0x6041: ("<H", lambda d: d.statusword()),
    0x6064: ("<i", lambda d: d.position_counts),
    0x2100: ("<i", lambda d: round(d.u_V * 1e6)),
    0x2101: ("<H", lambda d: d.seq),
    0x2102: ("<H", lambda d: d.seq),
}


class CanTwinNode:
    def __init__(self, bus: can.BusABC, drive: VirtualDrive, node_id: int = 1) -> None:
        self.drive, self.node_id = drive, node_id
        self.malformed = 0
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
        fb = self.drive.sync()
        self.network.send_message(self._tpdo, frames.encode_tpdo1(fb))
        self.drive.prepare()              # the next sample's integration, off the answer's path

    def close(self) -> None:
        self.network.disconnect()

    def __enter__(self) -> "CanTwinNode":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
