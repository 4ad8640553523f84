"""The spec tables of ``protocol/README.md``, written from the messages' field tables.

A block ``<!-- fields: TelemetrySample -->`` … ``<!-- /fields -->`` in the README holds the
table of that class; ``render`` rewrites every block, and a test fails when the README differs
from what it writes. ``python -m arcdrive.protocol.spec protocol/README.md`` rewrites the file.
"""
import math
import re
import sys
from enum import IntEnum, IntFlag

from arcdrive.protocol import layouts
from arcdrive.protocol import messages as m
from arcdrive.protocol.fields import (
    Ascii, Enum, Flags, Int, Items, Micro, Real, Sub, Text, table,
)

_TYPE = {"B": "u8", "H": "u16", "I": "u32", "Q": "u64", "i": "i32", "d": "f64"}
_POWERS = {0xFFFF_FFFF: "2³²−1", 0xFFFF_FFFF_FFFF_FFFF: "2⁶⁴−1"}
BLOCK = re.compile(r"(<!-- fields: (\w+) -->\n)(.*?)(<!-- /fields -->)", re.S)
HEADER = "| field | type | unit | range | meaning |\n|---|---|---|---|---|\n"


def _num(x: float) -> str:
    """10 → "10", -10 → "−10", 1e9 → "1e9", 2π·1250 → "7853.98"."""
    if x in _POWERS:
        return _POWERS[int(x)]
    sign = "−" if x < 0 else ""
    x = abs(x)
    if x == int(x):
        if x >= 1e4 and math.log10(x) == int(math.log10(x)):
            return f"{sign}1e{int(math.log10(x))}"
        return f"{sign}{int(x)}"
    return f"{sign}{x:.6g}"


def _members(cls: type[IntEnum] | type[IntFlag]) -> str:
    return ", ".join(f"{e.name} {e.value}" for e in cls)


def _escape(text: str) -> str:
    return text.replace("|", "\\|")


def _row(r, prefix: str) -> list[tuple[str, ...]]:
    name = prefix + r.name
    if isinstance(r, Sub):
        return [row for f in table(r.cls) for row in _row(f, name + ".")]
    unit = getattr(r, "unit", "") or "—"
    meaning = r.meaning
    if isinstance(r, Real):
        kind = _TYPE[r.code]
        rng = f"({_num(r.lo)}, {_num(r.hi)}]" if r.lo_open else f"{_num(r.lo)} … {_num(r.hi)}"
    elif isinstance(r, Int):
        kind = _TYPE[r.code]
        rng = f"{_num(r.lo)} … {_num(r.hi)}"
    elif isinstance(r, Micro):
        kind = f"{_TYPE[r.code]} (×1e-6 {r.unit})"
        rng = f"{_num(-r.max_abs)} … {_num(r.max_abs)}"
    elif isinstance(r, Enum):
        kind = _TYPE[r.code]
        values = [e.value for e in r.cls]
        rng = f"`{r.cls.__name__}` {min(values)} … {max(values)}"
        rng += ", or 0 = none" if r.optional else ""
        if len(r.cls) <= 16:  # MessageType's ids are the table above, not a cell
            meaning = f"{meaning}: {_members(r.cls)}"
    elif isinstance(r, Flags):
        kind, rng = _TYPE[r.code], f"`{r.cls.__name__}` bits"
        meaning = f"{meaning}: {_members(r.cls)}"
    elif isinstance(r, Ascii):
        kind, rng = f"{r.size} bytes ASCII", f"`{r.pattern.pattern}`"
    elif isinstance(r, Items):
        size = layouts.layout(r.cls, r.omit).size
        return [("count", _TYPE[r.count_code], "—", f"{r.count_min} … {r.count_max}",
                 f"then count × {r.cls.__name__} ({size} bytes): {r.meaning}")]
    elif isinstance(r, Text):
        return [("text length", _TYPE[r.length_code], "bytes", f"0 … {r.max_bytes}",
                 f"then that many bytes of UTF-8: {r.meaning}")]
    else:  # pragma: no cover - every kind is listed above
        raise TypeError(type(r).__name__)
    note = getattr(r, "note", "")
    if note:
        rng += (" " if note.startswith("(") else ", ") + note
    return [(name, kind, unit, rng, meaning)]


def markdown(cls: type) -> str:
    """The spec table of ``cls``, one line a wire field, in wire order."""
    rows = [row for r in table(cls) for row in _row(r, "")]
    return HEADER + "".join("| " + " | ".join(_escape(c) for c in row) + " |\n" for row in rows)


def render(readme: str) -> str:
    """``readme`` with every ``fields`` block rewritten from its class's table."""
    def block(match: re.Match) -> str:
        cls = getattr(m, match.group(2), None)
        if cls is None:
            raise KeyError(f"protocol/README.md names {match.group(2)!r}, not a message class")
        return match.group(1) + markdown(cls) + match.group(4)
    return BLOCK.sub(block, readme)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m arcdrive.protocol.spec PATH/TO/protocol/README.md", file=sys.stderr)
        return 2
    with open(args[0], encoding="utf-8") as f:
        text = f.read()
    new = render(text)
    if new != text:
        with open(args[0], "w", encoding="utf-8") as f:
            f.write(new)
        print(f"rewrote the field tables of {args[0]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
