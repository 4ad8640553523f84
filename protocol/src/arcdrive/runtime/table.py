"""Typed reads from a parsed TOML table: every failure names the key, the value and what would
be accepted, and unknown keys are errors (a typo must not silently fall back to a default).
The daemon's config and the twin's [node] table read through it.

    t = Table(data["node"], "node")
    x0 = t.real("x0_m", 0.0, lo=-10.0, hi=10.0, unit="m")
    t.done()                   # ConfigError naming the first key nobody read
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

from arcdrive.protocol.errors import ConfigError

_MISSING = object()


class Table:
    """One TOML table at dotted path ``where``; ``done()`` rejects the keys nobody read."""

    def __init__(self, data: Any, where: str) -> None:
        if not isinstance(data, dict):
            raise ConfigError(f"{where} = {data!r}; a table is required")
        self.data, self.where = data, where
        self._read: dict[str, None] = {}  # the keys asked for, in the order asked

    def key(self, name: str) -> str:
        return f"{self.where}.{name}" if self.where else name

    @property
    def read_keys(self) -> frozenset[str]:
        """The keys asked for so far (given or defaulted)."""
        return frozenset(self._read)

    def _get(self, name: str, default: Any) -> Any:
        self._read[name] = None
        value = self.data.get(name, _MISSING)
        if value is _MISSING:
            if default is _MISSING:
                raise ConfigError(f"{self.key(name)} is missing; it is required")
            return default
        return value

    def real(self, name: str, default: Any = _MISSING, *, lo: float | None = None,
             hi: float | None = None, lo_open: bool = False, unit: str = "") -> float:
        v = self._get(name, default)
        interval = f"{'(' if lo_open else '['}{lo if lo is not None else '-inf'}, " \
                   f"{hi if hi is not None else 'inf'}]" + (f" {unit}" if unit else "")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ConfigError(f"{self.key(name)} = {v!r}; a finite number in {interval} is accepted")
        if (lo is not None and (v < lo or (lo_open and v == lo))) or (hi is not None and v > hi):
            raise ConfigError(f"{self.key(name)} = {v!r}; a number in {interval} is accepted")
        return float(v)

    def integer(self, name: str, default: Any = _MISSING, *, lo: int | None = None,
                hi: int | None = None, unit: str = "") -> int:
        v = self._get(name, default)
        ok = isinstance(v, int) and not isinstance(v, bool)
        if not ok or (lo is not None and v < lo) or (hi is not None and v > hi):
            raise ConfigError(f"{self.key(name)} = {v!r}; an integer in [{lo}, {hi}]"
                              + (f" {unit}" if unit else "") + " is accepted")
        return int(v)

    def optional_int(self, name: str, *, lo: int, hi: int, unit: str = "") -> int | None:
        if self.data.get(name) is None:
            self._read[name] = None
            return None
        return self.integer(name, lo=lo, hi=hi, unit=unit)

    def boolean(self, name: str, default: Any = _MISSING) -> bool:
        """true or false; with ``default=None``, None when the key is not given."""
        v = self._get(name, default)
        if v is None and default is None:
            return None  # type: ignore[return-value]
        if not isinstance(v, bool):
            raise ConfigError(f"{self.key(name)} = {v!r}; true or false is accepted")
        return v

    def text(self, name: str, default: Any = _MISSING) -> str:
        v = self._get(name, default)
        if not isinstance(v, str) or not v:
            raise ConfigError(f"{self.key(name)} = {v!r}; a non-empty string is accepted")
        return v

    def optional_text(self, name: str) -> str | None:
        if self.data.get(name) is None:
            self._read[name] = None
            return None
        return self.text(name)

    def choice(self, name: str, accepted: Iterable[str], default: Any = _MISSING) -> str:
        """One of ``accepted``; with ``default=None``, None when the key is not given."""
        accepted = tuple(accepted)
        v = self._get(name, default)
        if v is None and default is None:
            return None  # type: ignore[return-value]
        if v not in accepted:
            raise ConfigError(f"{self.key(name)} = {v!r}; accepted: {', '.join(map(repr, accepted))}")
        return v

    def strings(self, name: str, default: Any = _MISSING) -> tuple[str, ...]:
        """A list of non-empty strings; with ``default=None``, None when the key is not given."""
        v = self._get(name, default)
        if v is None and default is None:
            return None  # type: ignore[return-value]
        if not isinstance(v, (list, tuple)) or not all(isinstance(s, str) and s for s in v):
            raise ConfigError(f"{self.key(name)} = {v!r}; a list of non-empty strings is accepted")
        return tuple(v)

    def checked(self, name: str, check: Callable[[Any], Any], default: Any = _MISSING) -> Any:
        """``check(value)``, which returns the value as parsed or raises TypeError saying what
        is expected; the default (unchecked) when the key is not given."""
        self._read[name] = None
        if name not in self.data:
            return self._get(name, default)
        v = self.data[name]
        try:
            return check(v)
        except TypeError as err:
            raise ConfigError(f"{self.key(name)} = {v!r} is not accepted; expected {err}") from None

    def table(self, name: str) -> "Table":
        return Table(self._get(name, {}), self.key(name))

    def done(self) -> None:
        unknown = sorted(set(self.data) - set(self._read))
        if unknown:
            raise ConfigError(f"{self.key(unknown[0])} = {self.data[unknown[0]]!r} is not a known "
                              f"key; accepted in {self.where or 'the top level'}: "
                              f"{', '.join(self._read)}")
