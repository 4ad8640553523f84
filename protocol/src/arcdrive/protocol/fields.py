"""Field kinds: each puts a Python value on the wire and takes it back, with one check for both.

A ``Record`` lists a dataclass's fields in wire order; the layouts in ``layouts`` give the
bytes. ``put`` appends wire values to a list, ``take`` consumes them from an iterator, so a
nested record (Status.stats) simply continues the same flat value list.
"""
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from enum import IntEnum, IntFlag
from typing import Any

from arcdrive.protocol import checks
from arcdrive.protocol.checks import Errors


@dataclass(frozen=True, slots=True)
class Real:
    name: str
    lo: float
    hi: float
    lo_open: bool = False

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(checks.real(v, self.name, self.lo, self.hi, E, self.lo_open))

    def take(self, it: Iterator, E: Errors) -> float:
        return checks.real(next(it), self.name, self.lo, self.hi, E, self.lo_open)


@dataclass(frozen=True, slots=True)
class Int:
    name: str
    lo: int
    hi: int

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(checks.integer(v, self.name, self.lo, self.hi, E))

    def take(self, it: Iterator, E: Errors) -> int:
        return checks.integer(next(it), self.name, self.lo, self.hi, E)


@dataclass(frozen=True, slots=True)
class Micro:
    """A float carried as an integer count of 1e-6 units (target voltage in µV)."""

    name: str
    max_abs: float

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(round(checks.real(v, self.name, -self.max_abs, self.max_abs, E) * 1e6))

    def take(self, it: Iterator, E: Errors) -> float:
        limit = round(self.max_abs * 1e6)
        return checks.integer(next(it), self.name + " (×1e-6)", -limit, limit, E) / 1e6


@dataclass(frozen=True, slots=True)
class Enum:
    """An IntEnum; with optional=True, None travels as 0."""

    name: str
    cls: type[IntEnum]
    optional: bool = False

    def put(self, v: Any, E: Errors, out: list) -> None:
        if v is None and self.optional:
            out.append(0)
        else:
            out.append(int(checks.member(v, self.cls, self.name, E)))

    def take(self, it: Iterator, E: Errors) -> IntEnum | None:
        v = next(it)
        if v == 0 and self.optional:
            return None
        return checks.member(v, self.cls, self.name, E)


@dataclass(frozen=True, slots=True)
class Flags:
    name: str
    cls: type[IntFlag]

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(int(checks.flags(v, self.cls, self.name, E)))

    def take(self, it: Iterator, E: Errors) -> IntFlag:
        return checks.flags(next(it), self.cls, self.name, E)


@dataclass(frozen=True, slots=True)
class Ascii:
    """Fixed-width, NUL-padded ASCII matching pattern."""

    name: str
    size: int
    pattern: re.Pattern[str]

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(checks.ascii_out(v, self.name, self.size, self.pattern, E))

    def take(self, it: Iterator, E: Errors) -> str:
        return checks.ascii_in(next(it), self.name, self.pattern, E)


class Record:
    """A dataclass's wire fields in order, plus a cross-field check run on both paths."""

    def __init__(self, cls: type, fields: tuple, check: Callable[[Any, Errors], None] | None = None):
        self.cls, self.fields, self.check = cls, fields, check

    def put(self, msg: Any, E: Errors, out: list) -> None:
        if type(msg) is not self.cls:
            raise E.out_of_range(f"expected a {self.cls.__name__}, got {type(msg).__name__}")
        for f in self.fields:
            f.put(getattr(msg, f.name), E, out)
        if self.check is not None:
            self.check(msg, E)

    def take(self, it: Iterator, E: Errors) -> Any:
        msg = self.cls(**{f.name: f.take(it, E) for f in self.fields})
        if self.check is not None:
            self.check(msg, E)
        return msg


@dataclass(frozen=True, slots=True)
class Sub:
    """A nested record, flattened into its parent's layout."""

    name: str
    record: Record

    def put(self, v: Any, E: Errors, out: list) -> None:
        self.record.put(v, E, out)

    def take(self, it: Iterator, E: Errors) -> Any:
        return self.record.take(it, E)
