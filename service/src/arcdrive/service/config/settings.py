"""One declaration per config key: the schema's dataclass field is the key (its name), its
default, its range and its meaning; the unit is the one the name's suffix states
(``arcdrive.protocol.units``). The loader reads every number through ``read_numbers``, the
reference ``reference()`` prints is rendered from the same fields, and a test holds the
package docstring and the shipped TOMLs in ``deploy/`` to them.

    period_s: float = setting(0.4e-3, "T_s, Sec. 5.3", lo=1e-4, hi=0.1)
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from arcdrive.runtime.table import Table
from arcdrive.protocol.units import unit_of


@dataclass(frozen=True, slots=True)
class Key:
    """What a schema field declares beyond its name and default."""

    meaning: str
    lo: float | None = None       # a number's accepted range; None: unbounded (or not a number)
    hi: float | None = None
    lo_open: bool = False         # lo itself refused


def setting(default: Any, meaning: str, *, lo: float | None = None, hi: float | None = None,
            lo_open: bool = False) -> Any:
    """A schema field that is a config key."""
    return dataclasses.field(default=default, metadata={"key": Key(meaning, lo, hi, lo_open)})


def declared(cls: type) -> dict[str, dataclasses.Field]:
    """The fields of ``cls`` that are config keys, by name, in declaration order."""
    return {f.name: f for f in dataclasses.fields(cls) if "key" in f.metadata}


def key_of(cls: type, name: str) -> Key:
    return declared(cls)[name].metadata["key"]


def default_of(cls: type, name: str) -> Any:
    return declared(cls)[name].default


def _kind(f: dataclasses.Field) -> str:
    """"float", "int" or "int | None" for a number, else the annotation as written."""
    return str(f.type).replace("Optional[int]", "int | None")


NUMBERS = ("float", "int", "int | None")


def read_numbers(t: Table, cls: type) -> dict[str, Any]:
    """Every number ``cls`` declares, read from ``t`` with its default and range."""
    out: dict[str, Any] = {}
    for name, f in declared(cls).items():
        k, kind = f.metadata["key"], _kind(f)
        unit = unit_of(name)
        if kind == "float":
            out[name] = t.real(name, f.default, lo=k.lo, hi=k.hi, lo_open=k.lo_open, unit=unit)
        elif kind == "int":
            out[name] = t.integer(name, f.default, lo=_int(k.lo), hi=_int(k.hi), unit=unit)
        elif kind == "int | None":
            out[name] = t.optional_int(name, lo=_int(k.lo), hi=_int(k.hi), unit=unit)
    return out


def _int(bound: float | None) -> int | None:
    return None if bound is None else int(bound)


def _shown(value: Any) -> str:
    if value is None:
        return "not set"
    value = getattr(value, "value", value)                      # an Enum: its TOML spelling
    if isinstance(value, bool):
        return str(value).lower()
    return repr(value) if isinstance(value, str) else f"{value:g}" if isinstance(value, float) else str(value)


def _range(f: dataclasses.Field) -> str:
    k = f.metadata["key"]
    if k.lo is None and k.hi is None:
        return "–"
    lo = "−inf" if k.lo is None else _number(k.lo)
    hi = "inf" if k.hi is None else _number(k.hi)
    return f"{'(' if k.lo_open else '['}{lo}, {hi}]"


def _number(v: float) -> str:
    return f"{int(v):,}" if float(v).is_integer() and abs(v) >= 1e4 else f"{v:g}"


def reference(tables: dict[str, type]) -> str:
    """A Markdown table per config table: key, unit, default, range, meaning."""
    out = []
    for where, cls in tables.items():
        out += [f"`[{where}]`", "", "| key | unit | default | range | meaning |", "|---|---|---|---|---|"]
        for name, f in declared(cls).items():
            out.append(f"| {name} | {unit_of(name) or '–'} | {_shown(f.default)} | {_range(f)} | "
                       f"{f.metadata['key'].meaning} |")
        out.append("")
    return "\n".join(out)
