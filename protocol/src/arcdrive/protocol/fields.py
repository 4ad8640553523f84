"""Field kinds, and the field table every message declares in its dataclass.

A message field is one row: its name (the dataclass attribute), struct code, unit, range and
meaning, written once as the attribute's default, e.g. ``y_m: float = real("m", -10, 10,
"measured position")``. Everything else derives from that row: the struct layout
(``layouts``), the codec's checks (``payloads``), the telemetry fast path, the spec tables
in ``protocol/README.md`` (``spec``) and the recording columns.

Wire order is the dataclass order, except a field declared with ``lead=True`` (the origin of
a command) goes first and a class may list ``WIRE_ORDER`` where the two differ. ``put``
appends wire values to a list, ``take`` consumes them from an iterator, so a nested record
(Status.stats) simply continues the same flat value list.
"""
import dataclasses
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from enum import IntEnum, IntFlag
from typing import Any

from arcdrive.protocol import checks
from arcdrive.protocol.checks import Errors

WIRE = "arcdrive.wire"  # the dataclasses.field metadata key holding a field's row
_MISSING: Any = dataclasses.MISSING
INT_RANGE = {"B": (0, 0xFF), "H": (0, 0xFFFF), "I": (0, 0xFFFF_FFFF),
             "Q": (0, 0xFFFF_FFFF_FFFF_FFFF), "i": (-0x8000_0000, 0x7FFF_FFFF)}


@dataclass(frozen=True, slots=True)
class Real:
    code: str
    unit: str
    lo: float
    hi: float
    meaning: str
    lo_open: bool = False
    note: str = ""  # what the spec adds to the range (cross-field rules, defaults)
    name: str = ""

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(checks.real(v, self.name, self.lo, self.hi, E, self.lo_open))

    def take(self, it: Iterator, E: Errors) -> float:
        return checks.real(next(it), self.name, self.lo, self.hi, E, self.lo_open)


@dataclass(frozen=True, slots=True)
class Int:
    code: str
    unit: str
    lo: int
    hi: int
    meaning: str
    note: str = ""
    name: str = ""

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(checks.integer(v, self.name, self.lo, self.hi, E))

    def take(self, it: Iterator, E: Errors) -> int:
        return checks.integer(next(it), self.name, self.lo, self.hi, E)


@dataclass(frozen=True, slots=True)
class Micro:
    """A float carried as an integer count of 1e-6 units (target voltage in µV)."""

    code: str
    unit: str
    max_abs: float
    meaning: str
    note: str = ""
    name: str = ""

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(round(checks.real(v, self.name, -self.max_abs, self.max_abs, E) * 1e6))

    def take(self, it: Iterator, E: Errors) -> float:
        limit = round(self.max_abs * 1e6)
        return checks.integer(next(it), self.name + " (×1e-6)", -limit, limit, E) / 1e6


@dataclass(frozen=True, slots=True)
class Enum:
    """An IntEnum; with optional=True, None travels as 0."""

    code: str
    cls: type[IntEnum]
    meaning: str
    optional: bool = False
    note: str = ""
    name: str = ""
    unit: str = ""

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
    code: str
    cls: type[IntFlag]
    meaning: str
    note: str = ""
    name: str = ""
    unit: str = ""

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(int(checks.flags(v, self.cls, self.name, E)))

    def take(self, it: Iterator, E: Errors) -> IntFlag:
        return checks.flags(next(it), self.cls, self.name, E)


@dataclass(frozen=True, slots=True)
class Ascii:
    """Fixed-width, NUL-padded ASCII matching pattern."""

    size: int
    pattern: re.Pattern[str]
    meaning: str
    note: str = ""
    name: str = ""
    unit: str = ""

    @property
    def code(self) -> str:
        return f"{self.size}s"

    def put(self, v: Any, E: Errors, out: list) -> None:
        out.append(checks.ascii_out(v, self.name, self.size, self.pattern, E))

    def take(self, it: Iterator, E: Errors) -> str:
        return checks.ascii_in(next(it), self.name, self.pattern, E)


@dataclass(frozen=True, slots=True)
class Sub:
    """A nested record, flattened into its parent's layout; lead=True puts it first."""

    cls: type
    meaning: str
    lead: bool = False
    name: str = ""
    record: "Record | None" = None

    @property
    def code(self) -> str:
        return "".join(f.code for f in wire_fields(self.cls))

    def put(self, v: Any, E: Errors, out: list) -> None:
        self.record.put(v, E, out)  # type: ignore[union-attr]

    def take(self, it: Iterator, E: Errors) -> Any:
        return self.record.take(it, E)  # type: ignore[union-attr]


@dataclass(frozen=True, slots=True)
class Items:
    """The repeated records that end a payload, after a count in the head."""

    cls: type
    count_code: str
    count_min: int
    count_max: int
    meaning: str
    omit: tuple[str, ...] = ()  # fields of cls an item leaves out (a Move's origin)
    name: str = ""


@dataclass(frozen=True, slots=True)
class Text:
    """Length-prefixed UTF-8 that ends a payload."""

    max_bytes: int
    meaning: str
    name: str = ""
    length_code: str = "B"


Row = Real | Int | Micro | Enum | Flags | Ascii | Sub
Tail = Items | Text


def wire(row: Row | Tail, default: Any = _MISSING) -> Any:
    """A dataclass field whose row is ``row`` (no default: a required field)."""
    return dataclasses.field(default=default, metadata={WIRE: row})


def real(unit: str, lo: float, hi: float, meaning: str, *, lo_open: bool = False,
         note: str = "", default: Any = _MISSING) -> Any:
    return wire(Real("d", unit, lo, hi, meaning, lo_open, note), default)


def integer(code: str, meaning: str, *, unit: str = "", lo: int | None = None,
            hi: int | None = None, note: str = "", default: Any = _MISSING) -> Any:
    full_lo, full_hi = INT_RANGE[code]
    return wire(Int(code, unit, full_lo if lo is None else lo, full_hi if hi is None else hi,
                    meaning, note), default)


def _bind(f: dataclasses.Field) -> Row | Tail:
    row = f.metadata.get(WIRE)
    if row is None:
        raise TypeError(f"field {f.name} declares no wire row")
    if isinstance(row, Sub):
        return dataclasses.replace(row, name=f.name, record=Record.of(row.cls))
    return dataclasses.replace(row, name=f.name)


def table(cls: type) -> tuple[Row | Tail, ...]:
    """Every row of ``cls``, named, in wire order (the tail, if any, last)."""
    rows = {f.name: _bind(f) for f in dataclasses.fields(cls)}
    order = getattr(cls, "WIRE_ORDER", None)
    if order is None:
        order = [n for n, r in rows.items() if getattr(r, "lead", False)]
        order += [n for n in rows if n not in order]
    assert sorted(order) == sorted(rows), cls
    return tuple(rows[n] for n in order)


def wire_fields(cls: type, omit: tuple[str, ...] = ()) -> tuple[Row, ...]:
    """The rows that sit in the fixed part of the payload (no tail), less ``omit``."""
    return tuple(r for r in table(cls)
                 if not isinstance(r, (Items, Text)) and r.name not in omit)


def tail(cls: type) -> Tail | None:
    rows = table(cls)
    tails = [r for r in rows if isinstance(r, (Items, Text))]
    assert len(tails) <= 1 and (not tails or rows[-1] is tails[0]), f"{cls}: the tail goes last"
    return tails[0] if tails else None


class Record:
    """A dataclass's wire fields in order, plus a cross-field check run on both paths."""

    def __init__(self, cls: type, fields: tuple, check: Callable[[Any, Errors], None] | None = None):
        self.cls, self.fields, self.check = cls, fields, check

    @classmethod
    def of(cls, msg_cls: type, omit: tuple[str, ...] = (),
           check: Callable[[Any, Errors], None] | None = None) -> "Record":
        return cls(msg_cls, wire_fields(msg_cls, omit), check)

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
