"""Streams the loop publishes: batched telemetry and parameter estimates θ̂."""
import re
from dataclasses import dataclass

from arcdrive.protocol import limits as X
from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.fields import Ascii, Flags, Items, integer, real, wire

THETA_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
UNIT = re.compile(r"[\x20-\x7e]*")  # printable ASCII; "" = dimensionless


@dataclass(frozen=True, slots=True)
class TelemetrySample:
    """One control cycle. e = y − y_d (Xu & Yao 2000, eq. 11); p = ė + k1·e (eq. 12)."""

    cycle: int = integer("I", "loop cycle counter", note="(wraps)")
    t_s: float = real("s", 0.0, X.TIME_MAX_S, "loop time (the loop's clock, not wall time)",
                      note="strictly increasing within a message (`InconsistentFields`)")
    y_d_m: float = real("m", -X.POSITION_MAX_M, X.POSITION_MAX_M, "desired position")
    y_m: float = real("m", -X.POSITION_MAX_M, X.POSITION_MAX_M, "measured position")
    e_m: float = real("m", -X.ERROR_MAX_M, X.ERROR_MAX_M,
                      "tracking error e = y − y_d (Xu & Yao 2000, eq. 11)")
    u_v: float = real("V", -X.VOLTAGE_MAX_V, X.VOLTAGE_MAX_V, "command sent to the drive")
    p_m_s: float = real("m/s", -X.P_MAX, X.P_MAX,
                        "p = ė + k₁e (eq. 12), what adaptation and robust feedback act on")
    flags: SampleFlags = wire(Flags("H", SampleFlags, "what held in this cycle"),
                              SampleFlags.NONE)


@dataclass(frozen=True, slots=True)
class Telemetry:
    """N consecutive samples (1 … TELEMETRY_N_MAX, default N = 50), t_s strictly increasing."""

    samples: tuple[TelemetrySample, ...] = wire(Items(
        TelemetrySample, "B", 1, X.TELEMETRY_N_MAX, "samples, oldest first"))


@dataclass(frozen=True, slots=True)
class ThetaEntry:
    """One adapted parameter θ̂_i with its projection bounds θ_min ≤ θ̂_i ≤ θ_max (eq. 9)."""

    name: str = wire(Ascii(X.NAME_BYTES, THETA_NAME, "parameter name",
                           note="unique in the message"))
    unit: str = wire(Ascii(X.NAME_BYTES, UNIT, "unit of value, min and max",
                           note='"" = dimensionless'))
    value: float = real("unit", -X.THETA_ABS_MAX, X.THETA_ABS_MAX, "θ̂ᵢ",
                        note="min ≤ value ≤ max (`InconsistentFields`)")
    min: float = real("unit", -X.THETA_ABS_MAX, X.THETA_ABS_MAX,
                      "projection bound θᵢ,min (eq. 9)", note="min ≤ max (`InconsistentFields`)")
    max: float = real("unit", -X.THETA_ABS_MAX, X.THETA_ABS_MAX, "projection bound θᵢ,max")


@dataclass(frozen=True, slots=True)
class Estimates:
    """θ̂ at time t_s: 1 … THETA_MAX entries, so extra adapted terms need no new message."""

    t_s: float = real("s", 0.0, X.TIME_MAX_S, "loop time")
    theta: tuple[ThetaEntry, ...] = wire(Items(ThetaEntry, "B", 1, X.THETA_MAX, "θ entries"))


# θ of Xu & Yao 2000 (eq. 5), with u in volts: mass, viscous friction, Coulomb friction,
# the 1st/3rd/5th harmonic ripple-force coefficients (sin, cos), and the nominal disturbance.
PAPER_THETA: tuple[tuple[str, str], ...] = (
    ("M", "V*s^2/m"),
    ("B", "V*s/m"),
    ("A_f", "V"),
    ("A_r1s", "V"),
    ("A_r1c", "V"),
    ("A_r3s", "V"),
    ("A_r3c", "V"),
    ("A_r5s", "V"),
    ("A_r5c", "V"),
    ("d_n", "V"),
)
