"""One declaration per config key: a dataclass field made with ``setting`` is the key (its
name), its default, its range and its meaning; the unit is the one its name's suffix states
(``arcdrive.protocol.units``). Standard library only, so that a dataclass of the protocol (the
robust gains of ``can.horizon``) declares its keys the same way the service's and the twin's
do; reading and rendering them is ``arcdrive.runtime.settings``.

    period_s: float = setting(0.4e-3, "T_s, Sec. 5.3", lo=1e-4, hi=0.1)
    period_m: float = setting(REQUIRED, "period of the force", lo=0.0, lo_open=True)
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

REQUIRED: Any = dataclasses.MISSING      # a key without a default: the table must give it


@dataclass(frozen=True, slots=True)
class Key:
    """What a field declares beyond its name and default."""

    meaning: str
    lo: float | None = None       # a number's accepted range; None: unbounded (or not a number)
    hi: float | None = None
    lo_open: bool = False         # lo itself refused


def setting(default: Any, meaning: str, *, lo: float | None = None, hi: float | None = None,
            lo_open: bool = False) -> Any:
    """A dataclass field that is a config key (``default=REQUIRED``: one without a default)."""
    return dataclasses.field(default=default, metadata={"key": Key(meaning, lo, hi, lo_open)})


def declared(cls: type) -> dict[str, dataclasses.Field]:
    """The fields of ``cls`` that are config keys, by name, in declaration order."""
    return {f.name: f for f in dataclasses.fields(cls) if "key" in f.metadata}


def key_of(cls: type, name: str) -> Key:
    return declared(cls)[name].metadata["key"]


def default_of(cls: type, name: str) -> Any:
    return declared(cls)[name].default


def required(f: dataclasses.Field) -> bool:
    return f.default is dataclasses.MISSING


def within(key: Key, value: float) -> bool:
    """``value`` lies in the range ``key`` declares."""
    if key.lo is not None and (value < key.lo or (key.lo_open and value == key.lo)):
        return False
    return key.hi is None or value <= key.hi


def interval(key: Key) -> str:
    """The range ``key`` declares as a Table's refusal spells it: [lo, hi], (lo, hi]."""
    lo = "-inf" if key.lo is None else key.lo
    hi = "inf" if key.hi is None else key.hi
    return f"{'(' if key.lo_open else '['}{lo}, {hi}]"
