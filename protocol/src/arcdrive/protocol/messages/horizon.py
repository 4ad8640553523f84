"""The split exchange with a drive (``protocol.can.horizon``): the master streams what DCARC's
desired compensation needs ahead of time, the drive closes the feedback on its own position
and answers with every sample it ran since the master's acknowledgement."""
from dataclasses import dataclass

from arcdrive.protocol import limits as X
from arcdrive.protocol.enums import DriveSampleFlags, Fault
from arcdrive.protocol.fields import Flags, Items, Micro, Sub, integer, real, wire
from arcdrive.protocol.messages.drive import POSITION_M_PER_COUNT, position_counts

HORIZON_MAX = 255       # elements in one DriveHorizon (HORIZON_MIN = 250 are sent)
BACKFILL_MAX = 64       # drive samples in one DriveHorizonFeedback
GAIN_MAX = 1.0e12       # |a gain|: a sanity bound, any unit


@dataclass(frozen=True, slots=True)
class HorizonGains:
    """The drive's feedback law and its own stop (eq. 12, 38; ``can.horizon.FeedbackParams``)."""

    k1_per_s: float = real("1/s", 0.0, GAIN_MAX, "k₁ of eq. (12)", lo_open=True)
    k_p1: float = real("V/(m/s)", 0.0, GAIN_MAX, "k_p1 of eq. (38)")
    k_p2: float = real("V/(m/s)", 0.0, GAIN_MAX, "k_p2 of eq. (38)")
    epsilon: float = real("V·m/s", 0.0, GAIN_MAX, "ε′ of eq. (38)", lo_open=True)
    p0_m_s: float = real("m/s", 0.0, X.P_MAX, "p₀ of eq. (38)")
    c: float = real("V/(m/s)^3", 0.0, GAIN_MAX, "the nonlinear gain of eq. (38) beyond p₀")
    ks_max: float = real("V/(m/s)", 0.0, GAIN_MAX, "the cap on k_s′", lo_open=True)
    u_limit_v: float = real("V", 0.0, X.VOLTAGE_MAX_V, "|u| limit", lo_open=True)
    period_s: float = real("s", 0.0, X.PERIOD_MAX_S, "T_s, one SYNC", lo_open=True)
    stroke_min_m: float = real("m", -X.POSITION_MAX_M, X.POSITION_MAX_M, "stroke, lower end")
    stroke_max_m: float = real("m", -X.POSITION_MAX_M, X.POSITION_MAX_M, "stroke, upper end",
                               note="above stroke_min_m (`InconsistentFields`)")
    stop_decel_m_s2: float = real("m/s^2", 0.0, X.ACCEL_MAX_M_S2,
                                  "deceleration of the drive's own stop", lo_open=True)
    a_max_m_s2: float = real("m/s^2", 0.0, X.ACCEL_MAX_M_S2,
                             "the hardest deceleration the own stop may use", lo_open=True)


@dataclass(frozen=True, slots=True)
class HorizonElement:
    """What the drive needs for one SYNC (eq. 20, 38)."""

    y_d_m: float = real("m", -X.POSITION_MAX_M, X.POSITION_MAX_M, "desired position y_d")
    v_d_m_s: float = real("m/s", -X.VELOCITY_MAX_M_S, X.VELOCITY_MAX_M_S, "desired velocity ẏ_d")
    u_a_v: float = real("V", -X.VOLTAGE_MAX_V, X.VOLTAGE_MAX_V,
                        "model compensation u_a = −φ_dᵀθ̂ (eq. 20)")
    h_v: float = real("V", 0.0, GAIN_MAX, "h of eq. (38): ‖θ_M‖‖φ_d‖ + δ_d")
    g_v_per_m: float = real("V/m", 0.0, GAIN_MAX,
                            "φ_dᵀΓφ_d over the θ̂ free of their bounds: how eq. (31) moves u_a "
                            "with e, for the samples u_a's θ̂ lacks (0: none)", default=0.0)


@dataclass(frozen=True, slots=True)
class DriveHorizon:
    """Master → drive, SYNC ``sync``: the elements of SYNC sync, sync + 1, … in order."""

    seq: int = integer("H", "sync mod 2¹⁶, echoed by the drive (as DriveCommand.seq)")
    controlword: int = integer("H", "CiA 402 controlword (0x6040), any value")
    sync: int = integer("Q", "this SYNC on the master's grid: elements[0] is its own")
    ack: int = integer("Q", "the master holds every drive sample before this SYNC")
    start: int = integer("Q", "the SYNC the trajectory in these elements begins at (0: the "
                         "master's own hold, taken any time): the drive refuses one that would "
                         "begin at a SYNC it ran otherwise")
    gains: HorizonGains = wire(Sub(HorizonGains, "the feedback law and the own stop"))
    elements: tuple[HorizonElement, ...] = wire(Items(
        HorizonElement, "B", 1, HORIZON_MAX, "one per SYNC from sync on"))


@dataclass(frozen=True, slots=True)
class DriveSample:
    """One SYNC as the drive ran it."""

    sync: int = integer("Q", "the SYNC")
    position_counts: int = position_counts("position latched at that SYNC, 1 count = 1 µm")
    y_d_m: float = real("m", -X.POSITION_MAX_M, X.POSITION_MAX_M,
                        "the y_d the drive tracked: its element's, or its own stop's; "
                        "the position itself while not enabled")
    u_v: float = wire(Micro("i", "V", X.VOLTAGE_MAX_V, "u the drive applied from that SYNC on"))
    flags: DriveSampleFlags = wire(Flags("B", DriveSampleFlags, "how the drive ran it"),
                                   DriveSampleFlags.NONE)

    @property
    def y_m(self) -> float:
        return self.position_counts * POSITION_M_PER_COUNT


@dataclass(frozen=True, slots=True)
class DriveHorizonFeedback:
    """Drive → master: the answer to SYNC ``sync``, with the samples the master lacks."""

    seq: int = integer("H", "echo of DriveHorizon.seq")
    statusword: int = integer("H", "CiA 402 statusword (0x6041)",
                              note="must encode a CiA 402 state (`InconsistentFields`)")
    position_counts: int = position_counts("position latched at SYNC sync, 1 count = 1 µm")
    sync: int = integer("Q", "the SYNC this answers")
    held: int = integer("H", "elements the drive holds after SYNC sync")
    start: int = integer("Q", "DriveHorizon.start of the elements the drive holds (0: the "
                         "master's own hold, or none loaded): the master hears from it that a "
                         "trajectory was refused")
    faults: Fault = wire(Flags("I", Fault, "faults the drive raised itself "
                               "(COMMAND_HORIZON_EXHAUSTED)"), Fault.NONE)
    samples: tuple[DriveSample, ...] = wire(Items(
        DriveSample, "B", 0, BACKFILL_MAX, "every sample after ack, oldest first"), ())

    @property
    def y_m(self) -> float:
        return self.position_counts * POSITION_M_PER_COUNT
