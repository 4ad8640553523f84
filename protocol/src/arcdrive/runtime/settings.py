"""Config keys declared with ``setting`` (``arcdrive.protocol.settings``), read and rendered:
``read_numbers`` reads every number a dataclass declares from a ``Table`` with its default and
range, and ``reference`` renders every declared key as Markdown. The service's and the twin's
loaders read through here, and their tests hold docstrings and shipped TOMLs to the same
fields.
"""
from __future__ import annotations

import dataclasses
from typing import Any

from arcdrive.protocol.settings import REQUIRED, Key, declared, default_of, key_of, required, setting, within
from arcdrive.protocol.units import unit_of
from arcdrive.runtime.table import Table

__all__ = ["REQUIRED", "Key", "declared", "default_of", "key_of", "read_number", "read_numbers",
           "reference", "required", "setting", "within", "NUMBERS"]

NUMBERS = ("float", "int", "int | None", "float | None")


def _kind(f: dataclasses.Field) -> str:
    """"float", "int", "int | None" or "float | None" for a number, else the annotation."""
    return str(f.type).replace("Optional[int]", "int | None").replace("Optional[float]", "float | None")


def read_number(t: Table, f: dataclasses.Field) -> Any:
    """The number field ``f`` declares, read from ``t`` (its default when not given)."""
    k, kind, name = f.metadata["key"], _kind(f), f.name
    unit = unit_of(name)
    default = () if required(f) else (f.default,)
    if kind.endswith("| None") and t.data.get(name) is None:
        t.checked(name, lambda v: v, None)
        return None
    if kind.startswith("float"):
        return t.real(name, *default, lo=k.lo, hi=k.hi, lo_open=k.lo_open, unit=unit)
    return t.integer(name, *default, lo=_int(k.lo), hi=_int(k.hi), unit=unit)


def read_numbers(t: Table, cls: type) -> dict[str, Any]:
    """Every number ``cls`` declares, read from ``t`` with its default and range."""
    return {name: read_number(t, f) for name, f in declared(cls).items() if _kind(f) in NUMBERS}


def _int(bound: float | None) -> int | None:
    return None if bound is None else int(bound)


def _shown(f: dataclasses.Field) -> str:
    if required(f):
        return "required"
    return "not set" if f.default is None else _toml(f.default)


def _toml(value: Any) -> str:
    """A default as a TOML file spells it (an Enum by its value)."""
    value = getattr(value, "value", value)
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(map(_toml, value)) + "]"
    return repr(value) if isinstance(value, str) else f"{value:g}" if isinstance(value, float) else str(value)


def _range(k: Key) -> str:
    if k.lo is None and k.hi is None:
        return "–"
    lo = "−inf" if k.lo is None else _number(k.lo)
    hi = "inf" if k.hi is None else _number(k.hi)
    return f"{'(' if k.lo_open else '['}{lo}, {hi}]"


def _number(v: float) -> str:
    return f"{int(v):,}" if float(v).is_integer() and abs(v) >= 1e4 else f"{v:g}"


def reference(tables: dict[str, type]) -> str:
    """A Markdown table per config table: key, unit, default, range, meaning (a | in it
    escaped)."""
    out = []
    for where, cls in tables.items():
        out += [f"`[{where}]`", "", "| key | unit | default | range | meaning |", "|---|---|---|---|---|"]
        for name, f in declared(cls).items():
            k = f.metadata["key"]
            out.append(f"| {name} | {unit_of(name) or '–'} | {_shown(f)} | {_range(k)} | "
                       + k.meaning.replace("|", "\\|") + " |")
        out.append("")
    return "\n".join(out)
