"""The three payload shapes: fixed, head + repeated records, head + trailing UTF-8 text.

``encode(msg, E)`` returns payload bytes; ``decode(payload)`` returns the message or raises a
DecodeError subclass. Lengths are checked before any unpacking, so struct never raises.
"""
import struct
from typing import Any

from arcdrive.protocol import checks
from arcdrive.protocol.checks import DECODING, Errors
from arcdrive.protocol.fields import Record, Sub


def _width(layout: struct.Struct) -> int:
    return len(layout.unpack(bytes(layout.size)))


def _count(record: Record) -> int:
    """How many wire values a record's fields fill, nested records flattened."""
    return sum(_count(f.record) if isinstance(f, Sub) else 1 for f in record.fields)  # type: ignore[arg-type, misc]  # a Sub in a built table has its record


def _head(head: struct.Struct, payload: bytes, name: str) -> tuple:
    """The head's values, once the payload is long enough to hold it."""
    if len(payload) < head.size:
        raise DECODING.length(f"{name} payload is {len(payload)} bytes; at least "
                              f"{head.size} are needed for its head")
    return head.unpack_from(payload)


class Fixed:
    def __init__(self, layout: struct.Struct, record: Record):
        assert _width(layout) == _count(record), record.cls
        self.layout, self.record, self.cls = layout, record, record.cls

    def encode(self, msg: Any, E: Errors) -> bytes:
        out: list = []
        self.record.put(msg, E, out)
        return self.layout.pack(*out)

    def decode(self, payload: bytes) -> Any:
        if len(payload) != self.layout.size:
            raise DECODING.length(
                f"{self.cls.__name__} payload is {len(payload)} bytes; exactly "
                f"{self.layout.size} are accepted")
        return self.record.take(iter(self.layout.unpack(payload)), DECODING)


class Array:
    """``head`` = the message's own fields + a count; then ``count`` item records.

    ``record`` describes the message's own fields (not the tuple) and its cross-field check.
    """

    def __init__(self, head: struct.Struct, record: Record, attr: str, item: struct.Struct,
                 item_record: Record, count_min: int, count_max: int):
        assert _width(head) == _count(record) + 1, record.cls
        assert _width(item) == _count(item_record), item_record.cls
        self.head, self.record, self.attr = head, record, attr
        self.item, self.item_record = item, item_record
        self.count_min, self.count_max, self.cls = count_min, count_max, record.cls
        self._bulk: dict[int, struct.Struct] = {}

    def _items_layout(self, n: int) -> struct.Struct:
        layout = self._bulk.get(n)
        if layout is None:
            layout = self._bulk[n] = struct.Struct("<" + self.item.format[1:] * n)
        return layout

    def encode(self, msg: Any, E: Errors) -> bytes:
        if type(msg) is not self.cls:
            raise E.out_of_range(f"expected a {self.cls.__name__}, got {type(msg).__name__}")
        items = getattr(msg, self.attr)
        if not isinstance(items, (tuple, list)):
            raise E.out_of_range(f"{self.attr} must be a tuple, got {type(items).__name__}")
        n = len(items)
        if not self.count_min <= n <= self.count_max:
            raise E.out_of_range(f"{self.cls.__name__} holds {n} {self.attr}; "
                                 f"{self.count_min} … {self.count_max} are accepted")
        out: list = []
        for f in self.record.fields:
            f.put(getattr(msg, f.name), E, out)
        out.append(n)
        flat: list = []
        for it in items:
            self.item_record.put(it, E, flat)
        if self.record.check is not None:
            self.record.check(msg, E)
        return self.head.pack(*out) + self._items_layout(n).pack(*flat)

    def decode(self, payload: bytes) -> Any:
        name = self.cls.__name__
        values = _head(self.head, payload, name)
        n = values[-1]
        if not self.count_min <= n <= self.count_max:
            raise DECODING.out_of_range(f"{name} count = {n}; {self.count_min} … "
                                        f"{self.count_max} are accepted")
        expected = self.head.size + n * self.item.size
        if len(payload) != expected:
            raise DECODING.inconsistent(
                f"{name} count = {n} needs {expected} payload bytes "
                f"({self.head.size} + {n} × {self.item.size}), but {len(payload)} were given")
        head_it = iter(values)
        kwargs = {f.name: f.take(head_it, DECODING) for f in self.record.fields}
        flat = iter(self._items_layout(n).unpack_from(payload, self.head.size))
        kwargs[self.attr] = tuple(self.item_record.take(flat, DECODING) for _ in range(n))
        msg = self.cls(**kwargs)
        if self.record.check is not None:
            self.record.check(msg, DECODING)
        return msg


class Text:
    """``head`` = the message's fields except ``text`` + the text's byte length; then text."""

    def __init__(self, head: struct.Struct, record: Record, max_bytes: int):
        assert _width(head) == _count(record) + 1, record.cls
        self.head, self.record, self.max_bytes, self.cls = head, record, max_bytes, record.cls

    def encode(self, msg: Any, E: Errors) -> bytes:
        out: list = []
        self.record.put(msg, E, out)
        raw = checks.utf8_out(msg.text, "text", self.max_bytes, E)
        out.append(len(raw))
        return self.head.pack(*out) + raw

    def decode(self, payload: bytes) -> Any:
        name = self.cls.__name__
        values = _head(self.head, payload, name)
        n = values[-1]
        if n > self.max_bytes:
            raise DECODING.out_of_range(f"{name} text length = {n}; at most "
                                        f"{self.max_bytes} bytes are accepted")
        if len(payload) != self.head.size + n:
            raise DECODING.inconsistent(
                f"{name} text length = {n} needs {self.head.size + n} payload bytes, "
                f"but {len(payload)} were given")
        text = checks.utf8_in(bytes(payload[self.head.size:]), "text", DECODING)
        it = iter(values)
        msg = self.cls(**{f.name: f.take(it, DECODING) for f in self.record.fields}, text=text)
        if self.record.check is not None:
            self.record.check(msg, DECODING)
        return msg
