"""Status (on request and at a low rate), and Heartbeat: a message of the schema that no key carries."""
from dataclasses import dataclass

from arcdrive.protocol import limits as X
from arcdrive.protocol.enums import ControlLaw, DriveState, Fault
from arcdrive.protocol.fields import Enum, Flags, Sub, integer, real, wire


def _t_s():
    return real("s", 0.0, X.TIME_MAX_S, "loop time")


def _state():
    return wire(Enum("B", DriveState, "CiA 402 state"))


def _faults():
    return wire(Flags("I", Fault, "active faults (DUPLICATE_DRIVE: a second drive or twin holds "
                               "the axis)"))


@dataclass(frozen=True, slots=True)
class LoopStats:
    """Real-time loop statistics since the loop started."""

    period_s: float = real("s", 0.0, X.PERIOD_MAX_S, "mean measured cycle period")
    jitter_s: float = real("s", 0.0, X.PERIOD_MAX_S, "max |measured period − nominal period|")
    overruns: int = integer("I", "cycles that took longer than the period")
    missed_feedback: int = integer("I", "rows flagged FEEDBACK_STALE: answers not in by the "
                                                 "deadline that needed them")
    cycles: int = integer("Q", "cycles run")


@dataclass(frozen=True, slots=True)
class Status:
    t_s: float = _t_s()
    state: DriveState = _state()
    faults: Fault = _faults()
    law: ControlLaw = wire(Enum("B", ControlLaw, "running control law"))
    stats: LoopStats = wire(Sub(LoopStats, "loop statistics"))
    daemon_id: int = integer("Q", "which daemon run answered: random per start, the id commands "
                             "carry in their origin (0 in process)", default=0)


@dataclass(frozen=True, slots=True)
class Heartbeat:
    t_s: float = _t_s()
    state: DriveState = _state()
    faults: Fault = _faults()
