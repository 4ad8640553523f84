"""The cyclic exchange with a drive, one pair per SYNC (CAN RPDO1 / TPDO1, or zenoh)."""
from dataclasses import dataclass
from typing import Any, ClassVar

from arcdrive.protocol import limits as X
from arcdrive.protocol.fields import Micro, integer, wire

UV_PER_V = 1_000_000  # target voltage 0x2100 is an int32 in µV
POSITION_M_PER_COUNT = 1.0e-6  # position actual 0x6064: encoder counts of 1 µm


def position_counts(meaning: str) -> Any:
    """A position in encoder counts (``POSITION_M_PER_COUNT``), within the wire's range."""
    limit = round(X.POSITION_MAX_M / POSITION_M_PER_COUNT)
    return integer("i", meaning, unit="count", lo=-limit, hi=limit)


@dataclass(frozen=True, slots=True)
class DriveCommand:
    """Controller → drive. u_v is sent as int32 µV: encoding rounds to the nearest µV."""

    WIRE_ORDER: ClassVar = ("controlword", "u_v", "seq")  # == CAN RPDO1 data

    seq: int = integer("H", "incremented every cycle, echoed by the drive")
    controlword: int = integer("H", "CiA 402 controlword (0x6040), any value")
    u_v: float = wire(Micro("i", "V", X.VOLTAGE_MAX_V, "target voltage (0x2100), on the wire an "
                            "int32 in µV: encoding rounds to the nearest µV"))


@dataclass(frozen=True, slots=True)
class DriveFeedback:
    """Drive → controller, sampled at SYNC."""

    WIRE_ORDER: ClassVar = ("statusword", "position_counts", "seq")  # == CAN TPDO1 data

    seq: int = integer("H", "echo of the DriveCommand.seq most recently applied")
    statusword: int = integer("H", "CiA 402 statusword (0x6041)",
                              note="must encode a CiA 402 state (`InconsistentFields`)")
    position_counts: int = position_counts(
        "position actual (0x6064), 1 count = 1 µm; `.y_m` gives metres")

    @property
    def y_m(self) -> float:
        return self.position_counts * POSITION_M_PER_COUNT
