"""Forces outside the controller's design model (eq. 7), switched on only by the twin's config.

Each effect is a frozen dataclass; additive ones give ``force_V(x_m, v_mps, t_s)`` with the sign
of an applied force (a positive value pushes towards +x, like u). The controller never sees these
objects: they exist to test whether adaptation, the robust term and the analyzer cope with, or
find, what nobody declared.

``EFFECTS`` (the end of this file) names each one for the twin's config and says which kind of
``arcdrive.protocol.effects`` it is: a new additive effect is its class and one line there.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Protocol

from arcdrive.protocol.effects import EffectKind
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.settings import REQUIRED, setting

MAX_INPUT_DELAY_S = 1.0  # a longer latency is a broken link, not a plant


class AdditiveEffect(Protocol):
    """An effect that adds a force to the stage's (``plant.applied_force_V``)."""

    def force_V(self, x_m: float, v_mps: float, t_s: float) -> float: ...


def _check(name: str, **values: float) -> None:
    for key, value in values.items():
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(f"effect {name}.{key} = {value!r}; a finite number is required")


@dataclass(frozen=True, slots=True)
class CableSpring:
    """Cable carrier pulling the stage back towards its rest point: F = -k (x - x_c)."""

    stiffness_v_per_m: float = setting(REQUIRED, "k of the spring")
    centre_m: float = setting(0.0, "x_c, its rest point")

    def __post_init__(self) -> None:
        _check("cable_spring", stiffness_v_per_m=self.stiffness_v_per_m, centre_m=self.centre_m)

    def force_V(self, x_m: float, v_mps: float, t_s: float) -> float:
        return -self.stiffness_v_per_m * (x_m - self.centre_m)


@dataclass(frozen=True, slots=True)
class PositionPeriodic:
    """A position-periodic force of any period (e.g. a second magnet track, a cogging slot)."""

    period_m: float = setting(REQUIRED, "its period along x", lo=0.0, lo_open=True)
    amplitude_v: float = setting(REQUIRED, "its amplitude")
    phase_rad: float = setting(0.0, "its phase at x = 0")

    def __post_init__(self) -> None:
        _check("position_periodic", period_m=self.period_m, amplitude_v=self.amplitude_v,
               phase_rad=self.phase_rad)
        if self.period_m <= 0:
            raise ConfigError(f"effect position_periodic.period_m = {self.period_m}; must be > 0")

    def force_V(self, x_m: float, v_mps: float, t_s: float) -> float:
        return self.amplitude_v * math.sin(2.0 * math.pi * x_m / self.period_m + self.phase_rad)


@dataclass(frozen=True, slots=True)
class TimePeriodic:
    """A time-periodic disturbance (e.g. a pump or a fan on the machine base)."""

    frequency_hz: float = setting(REQUIRED, "its frequency", lo=0.0, lo_open=True)
    amplitude_v: float = setting(REQUIRED, "its amplitude")
    phase_rad: float = setting(0.0, "its phase at t = 0")

    def __post_init__(self) -> None:
        _check("time_periodic", frequency_hz=self.frequency_hz, amplitude_v=self.amplitude_v,
               phase_rad=self.phase_rad)
        if self.frequency_hz <= 0:
            raise ConfigError(f"effect time_periodic.frequency_hz = {self.frequency_hz}; must be > 0")

    def force_V(self, x_m: float, v_mps: float, t_s: float) -> float:
        return self.amplitude_v * math.sin(2.0 * math.pi * self.frequency_hz * t_s + self.phase_rad)


@dataclass(frozen=True, slots=True)
class Disturbance:
    """The declared lumped disturbance Delta(t) of eq. (4): a constant plus an optional step."""

    offset_v: float = setting(0.0, "the constant part")
    step_v: float = setting(0.0, "a step added from step_time_s on")
    step_time_s: float = setting(0.0, "when the step comes")

    def __post_init__(self) -> None:
        _check("disturbance", offset_v=self.offset_v, step_v=self.step_v, step_time_s=self.step_time_s)

    def force_V(self, x_m: float, v_mps: float, t_s: float) -> float:
        return self.offset_v + (self.step_v if t_s >= self.step_time_s else 0.0)


@dataclass(frozen=True, slots=True)
class FrictionAsymmetry:
    """Direction-dependent friction: Coulomb (and stiction) and viscous levels are raised by the
    deltas when moving towards +x and lowered by them when moving towards -x."""

    coulomb_delta_v: float = setting(0.0, "Coulomb (and stiction) raised by this towards +x")
    viscous_delta_v_per_m_s: float = setting(0.0, "viscous level raised by this towards +x")

    def __post_init__(self) -> None:
        _check("friction_asymmetry", coulomb_delta_v=self.coulomb_delta_v,
               viscous_delta_v_per_m_s=self.viscous_delta_v_per_m_s)


@dataclass(frozen=True, slots=True)
class FrictionMap:
    """Coulomb (and stiction) and viscous friction that vary along the stroke: at x the
    levels are raised by the piecewise-linear interpolation of ``coulomb_v`` and
    ``viscous_v_per_m_s`` between ``knots_m`` (held at the end values beyond the end knots),
    a contaminated guideway or a preload that changes with position. The analyzer's
    ``friction_map`` family and the law's map columns use the same hats
    (``arcdrive.protocol.effects.hat``)."""

    knots_m: tuple[float, ...] = setting(REQUIRED, "two or more increasing positions")
    coulomb_v: tuple[float, ...] = setting(REQUIRED, "the Coulomb level added at each knot")
    viscous_v_per_m_s: tuple[float, ...] = setting((), "the viscous level added at each knot "
                                                   "(default: none)")

    def __post_init__(self) -> None:
        for name in ("knots_m", "coulomb_v", "viscous_v_per_m_s"):
            values = getattr(self, name)
            if isinstance(values, (int, float)):
                values = (values,)
            if not isinstance(values, (list, tuple)):
                raise ConfigError(f"effect friction_map.{name} = {values!r}; a list of numbers is required")
            object.__setattr__(self, name, tuple(values))
            _check("friction_map", **{f"{name}[{i}]": v for i, v in enumerate(values)})
        if not self.viscous_v_per_m_s:
            object.__setattr__(self, "viscous_v_per_m_s", (0.0,) * len(self.knots_m))
        k = self.knots_m
        if len(k) < 2 or any(b <= a for a, b in zip(k, k[1:])):
            raise ConfigError(f"effect friction_map.knots_m = {list(k)}; two or more increasing "
                              "positions (m) are required")
        for name in ("coulomb_v", "viscous_v_per_m_s"):
            if len(getattr(self, name)) != len(k):
                raise ConfigError(f"effect friction_map.{name} has {len(getattr(self, name))} values "
                                  f"for {len(k)} knots; one per knot is required")

    def levels(self, x_m: float) -> tuple[float, float]:
        """(δf_c, δB) at x: the interpolation between the knots."""
        k = self.knots_m
        if x_m <= k[0]:
            return self.coulomb_v[0], self.viscous_v_per_m_s[0]
        if x_m >= k[-1]:
            return self.coulomb_v[-1], self.viscous_v_per_m_s[-1]
        i = bisect.bisect_right(k, x_m) - 1
        w = (x_m - k[i]) / (k[i + 1] - k[i])
        c, b = self.coulomb_v, self.viscous_v_per_m_s
        return c[i] + w * (c[i + 1] - c[i]), b[i] + w * (b[i + 1] - b[i])


@dataclass(frozen=True, slots=True)
class PayloadStep:
    """A payload added (or removed, if negative) at a given time: M -> M + delta."""

    time_s: float = setting(REQUIRED, "when the payload changes")
    mass_delta_v_per_m_s2: float = setting(REQUIRED, "M changes by this (negative: removed)")

    def __post_init__(self) -> None:
        _check("payload_step", time_s=self.time_s, mass_delta_v_per_m_s2=self.mass_delta_v_per_m_s2)


@dataclass(frozen=True, slots=True)
class InputDelay:
    """The drive force acts ``delay_s`` after the command (bus, drive or sensor latency):
    i(t) = u(t - delay_s), u held over each sample. Any delay, a fraction of a sample included."""

    delay_s: float = setting(REQUIRED, "the drive force acts this long after the command",
                             lo=0.0, hi=MAX_INPUT_DELAY_S)

    def __post_init__(self) -> None:
        _check("input_delay", delay_s=self.delay_s)
        if not 0.0 <= self.delay_s <= MAX_INPUT_DELAY_S:
            raise ConfigError(f"effect input_delay.delay_s = {self.delay_s}; accepted: 0 to {MAX_INPUT_DELAY_S} s")



@dataclass(frozen=True, slots=True)
class Effects:
    """Every undeclared effect the twin applies. Empty by default: the twin is then exactly the
    declared stage (eqs. 1-4 with Stribeck friction, ripple, quantization)."""

    additive: tuple[AdditiveEffect, ...] = ()
    friction_asymmetry: FrictionAsymmetry | None = None
    payload_steps: tuple[PayloadStep, ...] = field(default_factory=tuple)
    input_delay: InputDelay | None = None
    friction_map: FrictionMap | None = None

    def mass_v_per_m_s2(self, base: float, t_s: float) -> float:
        mass = base
        for step in self.payload_steps:
            if t_s >= step.time_s:
                mass += step.mass_delta_v_per_m_s2
        if mass <= 0:
            raise ConfigError(f"payload_step makes the mass {mass} <= 0 at t = {t_s} s")
        return mass

    @property
    def empty(self) -> bool:
        return (not self.additive and self.friction_asymmetry is None and not self.payload_steps
                and self.input_delay is None and self.friction_map is None)


# config name -> (effect, the kind the analyzer reports and a law extension takes:
# arcdrive.protocol.effects.KINDS; None: declared in eq. (4), not an undeclared effect).
# An effect without force_V is one of Effects' own fields (the config parser places it).
EFFECTS: dict[str, tuple[type, EffectKind | None]] = {
    "cable_spring": (CableSpring, EffectKind.POSITION_SPRING),
    "position_spring": (CableSpring, EffectKind.POSITION_SPRING),  # the analyzer's name for it
    "position_periodic": (PositionPeriodic, EffectKind.POSITION_PERIODIC),
    "time_periodic": (TimePeriodic, EffectKind.TIME_PERIODIC),
    "friction_asymmetry": (FrictionAsymmetry, EffectKind.FRICTION_ASYMMETRY),
    "payload_step": (PayloadStep, EffectKind.PARAMETER_DRIFT),
    "input_delay": (InputDelay, EffectKind.INPUT_DELAY),
    "friction_map": (FrictionMap, EffectKind.FRICTION_MAP),
    "disturbance": (Disturbance, None),
}
