"""Law extensions as TOML: what a daemon persists and what a config or an analysis may hold.

    [[extensions]]
    kind = "position_periodic"     # arcdrive.protocol.effects.KINDS
    term = "sin"                   # one of the kind's terms
    parameter = 0.0133             # period_m here (0 for position, abs_velocity)
    theta0 = 0.021                 # V (unit by term: effects.theta_unit)
    theta_min = -0.063
    theta_max = 0.063
    rate = 500.0                   # Γ_k, >= 0

The values are checked by the same code as the wire message (``codec.encode``), so a file
and a message accept exactly the same sets.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.effects import KINDS, kind_named, term_named
from arcdrive.protocol.errors import ConfigError, EncodeError

_KEYS = ("kind", "term", "parameter", "theta0", "theta_min", "theta_max", "rate")
_NUMBERS = _KEYS[2:]


def checked(specs: Sequence[m.BasisSpec], where: str) -> tuple[m.BasisSpec, ...]:
    """``specs`` as a tuple, or ConfigError naming ``where`` and what the wire would refuse."""
    msg = m.LawExtensions(tuple(specs))
    try:
        codec.encode(msg)
    except EncodeError as err:
        raise ConfigError(f"{where}: {err}") from None
    return msg.specs


def from_tables(tables: Any, where: str = "extensions") -> tuple[m.BasisSpec, ...]:
    """A TOML array of tables (``[[extensions]]``) as checked specs."""
    if not isinstance(tables, list):
        raise ConfigError(f"{where} = {tables!r}; an array of tables ([[{where}]]) is accepted")
    specs = []
    for i, t in enumerate(tables):
        at = f"{where}[{i}]"
        if not isinstance(t, Mapping):
            raise ConfigError(f"{at} = {t!r}; a table with keys {', '.join(_KEYS)} is accepted")
        unknown = sorted(set(t) - set(_KEYS))
        missing = [k for k in _KEYS if k not in t and k != "parameter"]
        if unknown or missing:
            bad = f"{unknown[0]} is not a known key" if unknown else f"{missing[0]} is missing"
            raise ConfigError(f"{at}.{bad}; accepted keys: {', '.join(_KEYS)} (parameter "
                              "may be left out where the term takes none)")
        for k in _NUMBERS:
            v = t.get(k, 0.0)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ConfigError(f"{at}.{k} = {v!r}; a number is accepted")
        kind = kind_named(str(t["kind"]))
        try:
            term = term_named(str(t["term"]))
        except ConfigError as err:
            raise ConfigError(f"{at}.term: {err}") from None
        specs.append(m.BasisSpec(kind, term, float(t.get("parameter", 0.0)), float(t["theta0"]),
                                 float(t["theta_min"]), float(t["theta_max"]), float(t["rate"])))
    return checked(specs, where)


def to_dicts(specs: Sequence[m.BasisSpec]) -> list[dict[str, Any]]:
    """The specs as plain dicts (TOML tables, JSON objects), kind and term by name."""
    return [{"kind": KINDS[s.kind].name, "term": s.term.name.lower(), "parameter": s.parameter,
             "theta0": s.theta0, "theta_min": s.theta_min, "theta_max": s.theta_max,
             "rate": s.rate} for s in specs]


def to_toml(specs: Sequence[m.BasisSpec], header: str = "") -> str:
    """``[[extensions]]`` tables, numbers written so that they read back bit for bit."""
    lines = [f"# {line}" for line in header.splitlines()]
    for d in to_dicts(specs):
        lines += ["", "[[extensions]]"]
        lines += [f'{k} = "{v}"' if isinstance(v, str) else f"{k} = {float(v)!r}"
                  for k, v in d.items()]
    return "\n".join(lines) + "\n"
