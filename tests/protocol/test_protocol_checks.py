"""The field checks both codec sides share (``protocol.checks``): what each accepts at its edges,
and the exact text of each refusal, which names the field, the value and what is accepted."""
import math
import re
from enum import IntEnum, IntFlag

import pytest

from arcdrive.protocol import checks as c
from arcdrive.protocol.errors import (EncodeError, InvalidText, NonFiniteValue, OutOfRange)

D, E = c.DECODING, c.ENCODING


class Colour(IntEnum):
    RED = 1
    BLUE = 3


class Bits(IntFlag):
    A = 1
    B = 4


def _refused(fn, exc, text):
    with pytest.raises(exc) as err:
        fn()
    assert str(err.value) == text
    return err.value


def test_real_accepts_ints_and_the_closed_edges():
    assert c.real(2, "x_m", 0.0, 2.0, D) == 2.0 and type(c.real(2, "x_m", 0.0, 2.0, D)) is float
    assert c.real(0.0, "x_m", 0.0, 2.0, D) == 0.0
    assert c.real(1e-300, "x_m", 0.0, 2.0, D, lo_open=True) == 1e-300


@pytest.mark.parametrize("value, lo_open, exc, text", [
    (True, False, OutOfRange, "x_m must be a float, got bool True"),
    ("1", False, OutOfRange, "x_m must be a float, got str '1'"),
    (math.nan, False, NonFiniteValue, "x_m is nan; a finite float in [0.0, 2.0] is required"),
    (math.inf, True, NonFiniteValue, "x_m is inf; a finite float in (0.0, 2.0] is required"),
    (2.5, False, OutOfRange, "x_m = 2.5 is outside [0.0, 2.0]"),
    (-0.5, False, OutOfRange, "x_m = -0.5 is outside [0.0, 2.0]"),
    (0.0, True, OutOfRange, "x_m = 0.0 is outside (0.0, 2.0]"),
])
def test_real_refuses_with_the_interval(value, lo_open, exc, text):
    _refused(lambda: c.real(value, "x_m", 0.0, 2.0, D, lo_open), exc, text)
    _refused(lambda: c.real(value, "x_m", 0.0, 2.0, E, lo_open), EncodeError, text)


def test_integer_member_and_flags():
    assert c.integer(5, "n", 0, 5, D) == 5 and c.integer(0, "n", 0, 5, D) == 0
    _refused(lambda: c.integer(True, "n", 0, 5, D), OutOfRange, "n must be an int in [0, 5], got True")
    _refused(lambda: c.integer(2.0, "n", 0, 5, D), OutOfRange, "n must be an int in [0, 5], got 2.0")
    _refused(lambda: c.integer(6, "n", 0, 5, D), OutOfRange, "n = 6 is outside [0, 5]")
    assert c.member(3, Colour, "colour", D) is Colour.BLUE
    for bad in (2, True, "1"):
        _refused(lambda: c.member(bad, Colour, "colour", D), OutOfRange,
                 f"colour = {bad!r} is not a Colour; accepted: 1 (RED), 3 (BLUE)")
    assert c.flags(5, Bits, "bits", D) == Bits.A | Bits.B and c.flags(0, Bits, "bits", D) == 0
    for bad in (2, -1, True, 1.0):
        _refused(lambda: c.flags(bad, Bits, "bits", D), OutOfRange,
                 f"bits = {bad!r} has bits outside the defined Bits mask 0x5")


NAME = re.compile(r"[a-z_]+")


def test_ascii_out_and_in():
    assert c.ascii_out("ab_c", "key", 4, NAME, D) == b"ab_c"
    for bad in ("ab_cd", "AB", 3):
        _refused(lambda: c.ascii_out(bad, "key", 4, NAME, D), InvalidText,
                 f"key = {bad!r} must match [a-z_]+ in at most 4 ASCII bytes")
    assert c.ascii_in(b"ab\0\0\0", "key", NAME, D) == "ab"
    for raw in (b"ab\0X\0", b"ab\0\0X"):
        _refused(lambda: c.ascii_in(raw, "key", NAME, D), InvalidText,
                 f"key: bytes after the NUL terminator must all be NUL, got {raw!r}")
    _refused(lambda: c.ascii_in(b"a\xe9\0", "key", NAME, D), InvalidText, "key: b'a\\xe9' is not ASCII")
    _refused(lambda: c.ascii_in(b"AB\0", "key", NAME, D), InvalidText, "key = 'AB' does not match [a-z_]+")


def test_utf8_out_and_in():
    assert c.utf8_out("µm", "text", 3, D) == "µm".encode()
    _refused(lambda: c.utf8_out(b"x", "text", 3, D), InvalidText, "text must be a str, got bytes")
    _refused(lambda: c.utf8_out("\ud800", "text", 3, D), InvalidText,
             "text holds a lone surrogate; valid Unicode text is required")
    _refused(lambda: c.utf8_out("µmx", "text", 3, D), InvalidText,
             "text is 4 UTF-8 bytes; at most 3 are accepted")
    assert c.utf8_in("µm".encode(), "text", D) == "µm"
    _refused(lambda: c.utf8_in(b"a\xff", "text", D), InvalidText,
             "text is not valid UTF-8 (invalid start byte at byte 1)")


def test_encode_numbers_a_message_0_by_default_and_refuses_a_bool_seq():
    from arcdrive.protocol import codec
    from arcdrive.protocol.messages import DriveCommand

    msg = DriveCommand(seq=1, controlword=6, u_v=0.5)
    assert codec.decode_header(codec.encode(msg)).seq == 0
    assert codec.decode_header(codec.encode(msg, 7)).seq == 7
    with pytest.raises(EncodeError):
        codec.encode(msg, True)


class Even(IntFlag):  # no member of value 1: bit 0 lies outside its mask
    TWO = 2
    FOUR = 4


def test_flags_mask_is_only_the_defined_members():
    assert c.flags(6, Even, "even", D) == Even.TWO | Even.FOUR
    for bad in (1, 7):
        _refused(lambda: c.flags(bad, Even, "even", D), OutOfRange,
                 f"even = {bad} has bits outside the defined Even mask 0x6")
