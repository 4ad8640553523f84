"""The cyclic exchange with a drive, one pair per SYNC (CAN RPDO1 / TPDO1, or zenoh)."""
from dataclasses import dataclass

UV_PER_V = 1_000_000  # target voltage 0x2100 is an int32 in µV
POSITION_M_PER_COUNT = 1.0e-6  # position actual 0x6064: encoder counts of 1 µm


@dataclass(frozen=True, slots=True)
class DriveCommand:
    """Controller → drive. u_v is sent as int32 µV: encoding rounds to the nearest µV."""

    seq: int  # u16, incremented every cycle, echoed by the drive
    controlword: int  # CiA 402 0x6040, u16
    u_v: float  # target voltage (0x2100), |u_v| ≤ VOLTAGE_MAX_V


@dataclass(frozen=True, slots=True)
class DriveFeedback:
    """Drive → controller, sampled at SYNC."""

    seq: int  # u16: the DriveCommand.seq most recently applied
    statusword: int  # CiA 402 0x6041, u16
    position_counts: int  # 0x6064, i32, 1 count = 1 µm

    @property
    def y_m(self) -> float:
        return self.position_counts * POSITION_M_PER_COUNT
