"""Quantities as a person reads them, in one place for every command's text output."""
from __future__ import annotations


def duration_text(seconds: float) -> str:
    """0.000641 -> "641 µs", 0.5007 -> "501 ms", 2.5 -> "2.5 s" (three significant digits)."""
    a = abs(seconds)
    if a < 1e-3:
        return f"{seconds * 1e6:.3g} µs"
    if a < 1.0:
        return f"{seconds * 1e3:.3g} ms"
    return f"{seconds:.3g} s"


def unit_text(unit: str) -> str:
    """The wire's ASCII unit ("V*s^2/m", "us") as a person reads it ("V·s²/m", "µs")."""
    text = unit.replace("*", "·").replace("^2", "²").replace("^3", "³")
    return "µs" if text == "us" else text
