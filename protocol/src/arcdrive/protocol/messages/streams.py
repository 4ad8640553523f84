"""Streams the loop publishes: batched telemetry and parameter estimates θ̂."""
from dataclasses import dataclass

from arcdrive.protocol.enums import SampleFlags


@dataclass(frozen=True, slots=True)
class TelemetrySample:
    """One control cycle. e = y − y_d (Xu & Yao 2000, eq. 11); p = ė + k1·e (eq. 12)."""

    cycle: int  # loop cycle counter, u32, wraps
    t_s: float  # loop time of the sample (the loop's clock, not wall time)
    y_d_m: float  # desired position
    y_m: float  # measured position
    e_m: float  # tracking error
    u_v: float  # control command sent to the drive, volts
    p_m_s: float  # the variable p the adaptation and robust feedback act on
    flags: SampleFlags = SampleFlags.NONE


@dataclass(frozen=True, slots=True)
class Telemetry:
    """N consecutive samples (1 … TELEMETRY_N_MAX, default N = 50), t_s strictly increasing."""

    samples: tuple[TelemetrySample, ...]


@dataclass(frozen=True, slots=True)
class ThetaEntry:
    """One adapted parameter θ̂_i with its projection bounds θ_min ≤ θ̂_i ≤ θ_max (eq. 9)."""

    name: str  # [A-Za-z_][A-Za-z0-9_]*, at most 16 ASCII bytes, unique in a message
    unit: str  # printable ASCII, at most 16 bytes, e.g. "V*s^2/m"
    value: float
    min: float
    max: float


@dataclass(frozen=True, slots=True)
class Estimates:
    """θ̂ at time t_s: 1 … THETA_MAX entries, so extra adapted terms need no new message."""

    t_s: float
    theta: tuple[ThetaEntry, ...]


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
