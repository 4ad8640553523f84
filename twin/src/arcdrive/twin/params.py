"""Declared parameters of the stage: what the controller's design model (eq. 7) could know.

Units follow the paper (service/law/PAPER.md item 9): the input u is in volts, so mass is in V/(m/s^2),
viscous friction in V/(m/s) and every force in V.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.settings import setting


@dataclass(frozen=True, slots=True)
class FrictionParams:
    """Stribeck friction with stiction (eq. 3, sign as service/law/PAPER.md item 2: friction opposes motion).

    F_f(v) = B v + [f_c + (f_s - f_c) exp(-|v / v_s|^xi)] sgn(v) while sliding; while stuck the
    stage holds as long as |net applied force| <= f_s.
    """

    viscous_v_per_m_s: float = setting(0.25, "B, identified value eq. (32)", lo=0.0)
    coulomb_v: float = setting(0.06, "f_c, the level A_f of eq. (32)", lo=0.0)
    stiction_v: float = setting(0.08, "f_s: breakaway level (not given by the paper); may be "
                                "below f_c", lo=0.0)
    stribeck_velocity_m_s: float = setting(0.005, "v_s: velocity scale of the Stribeck dip",
                                           lo=0.0, lo_open=True)
    stribeck_exponent: float = setting(2.0, "xi: shape of the dip (Gaussian for 2)", lo=0.0,
                                       lo_open=True)

    def __post_init__(self) -> None:
        _finite(self, "viscous_v_per_m_s", "coulomb_v", "stiction_v",
                "stribeck_velocity_m_s", "stribeck_exponent")
        if self.viscous_v_per_m_s < 0 or self.coulomb_v < 0:
            raise ConfigError("friction: viscous_v_per_m_s and coulomb_v must be >= 0")
        if self.stiction_v < 0:
            # f_s below f_c is allowed: friction that rises with speed at low speed (a negative
            # Stribeck excess), as the analyzer measures on the EMPS ball screw
            raise ConfigError(f"friction.stiction_v = {self.stiction_v}; the breakaway level must be >= 0")
        if self.stribeck_velocity_m_s <= 0 or self.stribeck_exponent <= 0:
            raise ConfigError("friction: stribeck_velocity_m_s and stribeck_exponent must be > 0")


# Default ripple: (harmonic, sin amplitude V, cos amplitude V). Peak about 0.04 V, i.e. two thirds
# of the Coulomb level, each coefficient well inside the paper's bounds of +-0.07 V (eq. 34);
# the 1st harmonic dominates and the 3rd and 5th are the next (Sec. 5.1, Fig. 2).
DEFAULT_RIPPLE: tuple[tuple[int, float, float], ...] = (
    (1, 0.025, -0.010),
    (3, 0.012, 0.008),
    (5, -0.006, 0.004),
)


@dataclass(frozen=True, slots=True)
class RippleParams:
    """Force ripple F_r(x) = sum_k a_k sin(k w x) + b_k cos(k w x), w = 2 pi / P (eq. 5)."""

    pitch_m: float = setting(0.060, "P, magnet pitch", lo=0.0, lo_open=True)
    harmonics: tuple[tuple[int, float, float], ...] = setting(
        DEFAULT_RIPPLE, "[order, sin_V, cos_V] per harmonic of eq. (5)")

    def __post_init__(self) -> None:
        _finite(self, "pitch_m")
        if self.pitch_m <= 0:
            raise ConfigError(f"ripple.pitch_m = {self.pitch_m}; a positive pitch in m is required")
        for entry in self.harmonics:
            if len(entry) != 3 or int(entry[0]) != entry[0] or entry[0] < 1:
                raise ConfigError(f"ripple.harmonics entry {entry!r}: expected [order>=1, sin_V, cos_V]")
            if not all(math.isfinite(float(v)) for v in entry[1:]):
                raise ConfigError(f"ripple.harmonics entry {entry!r} holds a non-finite amplitude")

    def force_V(self, x_m: float) -> float:
        w = 2.0 * math.pi / self.pitch_m
        return sum(a * math.sin(k * w * x_m) + b * math.cos(k * w * x_m) for k, a, b in self.harmonics)


@dataclass(frozen=True, slots=True)
class TwinOptions:
    """Sampling, sensing and actuation details; each optional effect is off at its default."""

    sample_period_s: float = setting(0.4e-3, "T_s, Sec. 5.3", lo=0.0, lo_open=True)
    encoder_resolution_m: float = setting(1e-6, "1 um after quadrature, Sec. 5.1", lo=0.0,
                                          lo_open=True)
    stroke_min_m: float = setting(-0.2, "hard end stop (a 0.4 m stroke centred on 0)")
    stroke_max_m: float = setting(0.2, "hard end stop (above stroke_min_m)")
    input_limit_v: float | None = setting(None, "saturation of u; not set: none", lo=0.0,
                                          lo_open=True)
    computation_delay_samples: int = setting(0, "1: u computed at k is applied from k+1",
                                             lo=0, hi=1)
    current_loop_tau_s: float = setting(0.0, "first-order current-loop lag; 0: an ideal "
                                        "current loop", lo=0.0)
    noise_std_m: float = setting(0.0, "seeded Gaussian position noise before quantization",
                                 lo=0.0)
    seed: int = setting(0, "the seed of the position noise")

    def __post_init__(self) -> None:
        _finite(self, "sample_period_s", "encoder_resolution_m", "stroke_min_m", "stroke_max_m",
                "current_loop_tau_s", "noise_std_m")
        if self.sample_period_s <= 0 or self.encoder_resolution_m <= 0:
            raise ConfigError("options: sample_period_s and encoder_resolution_m must be > 0")
        if not self.stroke_min_m < self.stroke_max_m:
            raise ConfigError(
                f"options: stroke_min_m = {self.stroke_min_m} must be below stroke_max_m = {self.stroke_max_m}")
        if self.input_limit_v is not None and not (math.isfinite(self.input_limit_v) and self.input_limit_v > 0):
            raise ConfigError(f"options.input_limit_v = {self.input_limit_v}; a positive volt limit or none")
        if self.computation_delay_samples not in (0, 1):
            raise ConfigError(
                f"options.computation_delay_samples = {self.computation_delay_samples}; accepted: 0 or 1")
        if self.current_loop_tau_s < 0 or self.noise_std_m < 0:
            raise ConfigError("options: current_loop_tau_s and noise_std_m must be >= 0")


@dataclass(frozen=True, slots=True)
class StageParams:
    """The stage as the paper identified it with the 20 lb payload (eq. 32)."""

    mass_v_per_m_s2: float = setting(0.06, "M; 0.02 without the 20 lb payload", lo=0.0,
                                     lo_open=True)
    friction: FrictionParams = field(default_factory=FrictionParams)
    ripple: RippleParams = field(default_factory=RippleParams)
    options: TwinOptions = field(default_factory=TwinOptions)

    def __post_init__(self) -> None:
        _finite(self, "mass_v_per_m_s2")
        if self.mass_v_per_m_s2 <= 0:
            raise ConfigError(f"mass_v_per_m_s2 = {self.mass_v_per_m_s2}; a positive mass is required")

    @classmethod
    def unloaded(cls, **changes) -> "StageParams":
        """The stage with the payload removed (M = 0.02, Sec. 5.3)."""
        return cls(mass_v_per_m_s2=0.02, **changes)


def _finite(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(f"{type(obj).__name__}.{name} = {value!r}; a finite number is required")
