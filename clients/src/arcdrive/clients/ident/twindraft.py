"""The twin file ``analyze --twin-out`` is building: what each family's ``twin()`` adds to.

A family writes its accepted effect as the twin's own representation of its kind
(``twinout`` renders the draft as TOML); values are in the twin's unit, the recording's input
column (V), and each carries a comment saying where it came from.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class Value:
    key: str
    value: float | tuple[float, ...]    # a tuple is a TOML array (friction_map's knots)
    comment: str


@dataclass
class TwinDraft:
    """The twin file being built: sections of values, and the effects list."""

    gain: float
    unit: str
    source: str
    t0_s: float
    sections: dict[str, list[Value]] = field(default_factory=dict)
    effects: list[tuple[str, list[Value]]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # what was found but not written, and why

    def force(self, fitted: float) -> float:
        """A fitted force coefficient in the twin's unit (the input column's)."""
        return fitted / self.gain

    def said(self, what: str, fitted: float, unit: str) -> str:
        """The comment: what it is, the fitted value in the model's unit, where from."""
        scale = f" / {self.gain:.10g} {self.unit}/V" if self.gain != 1.0 else ""
        return f"{what}: {fitted:.7g} {unit}{scale}; {self.source}"

    def put(self, section: str, key: str, value: float, comment: str) -> None:
        self.sections.setdefault(section, [])
        self.sections[section] = [v for v in self.sections[section] if v.key != key]
        self.sections[section].append(Value(key, value, comment))

    @property
    def mass_unit(self) -> str:
        """The unit of a fitted mass in the model's input unit."""
        return "kg" if self.unit == "N" else f"{self.unit}·s²/m"


def wrap(phase: float) -> float:
    """A phase in (-π, π]."""
    return math.remainder(phase, 2.0 * math.pi)
