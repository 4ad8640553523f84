"""Field checks shared by encoders and decoders, so both sides enforce one rule set.

Each check takes an ``Errors`` family: encoders pass ENCODING (every failure is EncodeError),
decoders pass DECODING (each failure its own DecodeError subclass).
"""
import functools
import math
import re
from enum import IntEnum, IntFlag
from typing import NamedTuple

from arcdrive.protocol.errors import (
    EncodeError, InconsistentFields, InvalidText, NonFiniteValue, OutOfRange, WrongLength,
)


class Errors(NamedTuple):
    length: type[Exception]
    non_finite: type[Exception]
    out_of_range: type[Exception]
    inconsistent: type[Exception]
    text: type[Exception]


DECODING = Errors(WrongLength, NonFiniteValue, OutOfRange, InconsistentFields, InvalidText)
ENCODING = Errors(EncodeError, EncodeError, EncodeError, EncodeError, EncodeError)


def real(x: object, name: str, lo: float, hi: float, E: Errors, lo_open: bool = False) -> float:
    """A finite float in [lo, hi] (or (lo, hi] with lo_open)."""
    if type(x) is not float:
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise E.out_of_range(f"{name} must be a float, got {type(x).__name__} {x!r}")
        x = float(x)
    interval = f"{'(' if lo_open else '['}{lo!r}, {hi!r}]"
    if not math.isfinite(x):
        raise E.non_finite(f"{name} is {x!r}; a finite float in {interval} is required")
    if x > hi or x < lo or (lo_open and x == lo):
        raise E.out_of_range(f"{name} = {x!r} is outside {interval}")
    return x


def integer(x: object, name: str, lo: int, hi: int, E: Errors) -> int:
    if isinstance(x, bool) or not isinstance(x, int):
        raise E.out_of_range(f"{name} must be an int in [{lo}, {hi}], got {x!r}")
    if not lo <= x <= hi:
        raise E.out_of_range(f"{name} = {x} is outside [{lo}, {hi}]")
    return int(x)


def member(x: object, cls: type[IntEnum], name: str, E: Errors) -> IntEnum:
    """An IntEnum member from itself or its integer id."""
    try:
        if isinstance(x, bool) or not isinstance(x, int):
            raise ValueError
        return cls(x)
    except ValueError:
        accepted = ", ".join(f"{m.value} ({m.name})" for m in cls)
        raise E.out_of_range(f"{name} = {x!r} is not a {cls.__name__}; accepted: {accepted}") from None


@functools.cache
def _mask(cls: type[IntFlag]) -> int:
    known = 0
    for m in cls:
        known |= m.value
    return known


def flags(x: object, cls: type[IntFlag], name: str, E: Errors) -> IntFlag:
    """An IntFlag with no bits outside the defined members."""
    known = _mask(cls)
    if isinstance(x, bool) or not isinstance(x, int) or x < 0 or x & ~known:
        raise E.out_of_range(
            f"{name} = {x!r} has bits outside the defined {cls.__name__} mask 0x{known:X}")
    return cls(x)


def ascii_out(s: object, name: str, size: int, pattern: re.Pattern[str], E: Errors) -> bytes:
    """A str matching pattern, as size bytes of NUL-padded ASCII."""
    if not isinstance(s, str) or not pattern.fullmatch(s) or len(s) > size:
        raise E.text(f"{name} = {s!r} must match {pattern.pattern} in at most {size} ASCII bytes")
    return s.encode("ascii")


def ascii_in(raw: bytes, name: str, pattern: re.Pattern[str], E: Errors) -> str:
    """The inverse of ascii_out: text, then only NUL padding."""
    text, _, pad = raw.partition(b"\0")
    if pad.strip(b"\0"):
        raise E.text(f"{name}: bytes after the NUL terminator must all be NUL, got {raw!r}")
    try:
        s = text.decode("ascii")
    except UnicodeDecodeError:
        raise E.text(f"{name}: {text!r} is not ASCII") from None
    if not pattern.fullmatch(s):
        raise E.text(f"{name} = {s!r} does not match {pattern.pattern}")
    return s


def utf8_out(s: object, name: str, max_bytes: int, E: Errors) -> bytes:
    if not isinstance(s, str):
        raise E.text(f"{name} must be a str, got {type(s).__name__}")
    try:
        raw = s.encode("utf-8")
    except UnicodeEncodeError:
        raise E.text(f"{name} holds a lone surrogate; valid Unicode text is required") from None
    if len(raw) > max_bytes:
        raise E.text(f"{name} is {len(raw)} UTF-8 bytes; at most {max_bytes} are accepted")
    return raw


def utf8_in(raw: bytes, name: str, E: Errors) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise E.text(f"{name} is not valid UTF-8 ({err.reason} at byte {err.start})") from None
