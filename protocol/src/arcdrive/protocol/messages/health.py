"""Status (on request and at a low rate) and the heartbeat (liveness, a few Hz)."""
from dataclasses import dataclass

from arcdrive.protocol.enums import ControlLaw, DriveState, Fault


@dataclass(frozen=True, slots=True)
class LoopStats:
    """Real-time loop statistics since the loop started."""

    period_s: float  # mean measured cycle period
    jitter_s: float  # max |measured period − nominal period|, ≥ 0
    overruns: int  # cycles that took longer than the period, u32
    missed_feedback: int  # cycles without fresh drive feedback, u32
    cycles: int  # cycles run, u64


@dataclass(frozen=True, slots=True)
class Status:
    t_s: float
    state: DriveState
    faults: Fault
    law: ControlLaw
    stats: LoopStats
    daemon_id: int = 0  # u64, random per daemon run: which daemon answered (0 = in process)


@dataclass(frozen=True, slots=True)
class Heartbeat:
    t_s: float
    state: DriveState
    faults: Fault
