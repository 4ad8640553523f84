"""Telemetry's hot path: the same rules as the generic Array shape, checked per column.

At 2.5 kHz the loop encodes one Telemetry every N cycles, so it must be cheap. The fast path
checks whole columns at once (min/max, and finiteness by their sum); whenever it finds
anything wrong it hands the message to the generic path, which finds the field and raises the
precise error.
Its columns are ``TelemetrySample``'s field table (``fields``): a new field needs nothing here.
"""
import math
import operator
from itertools import chain
from typing import Any

from arcdrive.protocol import limits as X
from arcdrive.protocol.checks import DECODING, Errors
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.fields import Flags, Int, Micro, Real, wire_fields
from arcdrive.protocol.messages import Telemetry, TelemetrySample
from arcdrive.protocol.shapes import Array

_ROWS = wire_fields(TelemetrySample)
assert [r.name for r in _ROWS] == list(TelemetrySample.__dataclass_fields__), \
    "the fast path builds samples positionally: wire order must be the dataclass order"
_W = len(_ROWS)  # wire values per sample
_ROW = operator.attrgetter(*(r.name for r in _ROWS))
_REAL = tuple((k, r.lo, r.hi, r.lo_open) for k, r in enumerate(_ROWS) if isinstance(r, Real))
_INT = tuple((k, r.lo, r.hi) for k, r in enumerate(_ROWS) if isinstance(r, Int))
_FLAG = tuple((k, r.cls) for k, r in enumerate(_ROWS) if isinstance(r, Flags))
assert len(_REAL) + len(_INT) + len(_FLAG) == _W, "a TelemetrySample row the fast path lacks"
_T = next(k for k, r in enumerate(_ROWS) if r.name == "t_s")  # strictly increasing
_MASK = {k: sum(f.value for f in cls) for k, cls in _FLAG}
_SAMPLE = {TelemetrySample}


_REAL_IDX = tuple(k for k, *_ in _REAL)
_REALS = operator.itemgetter(*_REAL_IDX) if len(_REAL_IDX) > 1 else lambda c: (c[_REAL_IDX[0]],)
_INTS = tuple(k for k, *_ in _INT)
_FLOAT, _INTEGER = {float}, {int}
_FLAG_TYPES = {k: {int, cls} for k, cls in _FLAG}


def _columns_ok(cols: list | tuple) -> bool:
    """Every column (a sequence per field) finite and within its row's range."""
    if not all(map(_all_finite, _REALS(cols))):
        return False
    for col, lo, hi, lo_open in _REAL:
        c = cols[col]
        if min(c) < lo or max(c) > hi or (lo_open and min(c) == lo):
            return False
    for col, lo, hi in _INT:
        c = cols[col]
        if min(c) < lo or max(c) > hi:
            return False
    for col, _ in _FLAG:
        c = cols[col]
        if min(c) < 0:
            return False
        mask = 0
        for f in set(c):
            mask |= f
        if mask & ~_MASK[col]:
            return False
    times = cols[_T]
    return all(map(operator.lt, times, times[1:]))


def _types_ok(cols: list) -> bool:
    if set(map(type, chain.from_iterable(_REALS(cols)))) != _FLOAT:
        return False
    for col in _INTS:
        if set(map(type, cols[col])) != _INTEGER:
            return False
    for col, _ in _FLAG:
        if not set(map(type, cols[col])) <= _FLAG_TYPES[col]:
            return False
    return True


class _Members(dict):
    """value -> flag member, made on first sight (decoding builds no member twice)."""

    def __init__(self, cls: type) -> None:
        super().__init__()
        self.cls = cls

    def __missing__(self, v: int) -> Any:
        f = self[v] = self.cls(v)
        return f


_SLICES = tuple(slice(k, None, _W) for k in range(_W))
_MEMBERS = tuple((k, _Members(cls).__getitem__) for k, cls in _FLAG)


class TelemetryArray(Array):
    def encode(self, msg: Any, E: Errors) -> bytes:
        samples = getattr(msg, "samples", None)
        if type(msg) is Telemetry and type(samples) is tuple \
                and 1 <= len(samples) <= X.TELEMETRY_N_MAX \
                and set(map(type, samples)) == _SAMPLE:
            flat = list(chain.from_iterable(map(_ROW, samples)))
            cols = list(map(flat.__getitem__, _SLICES))
            if _types_ok(cols) and _columns_ok(cols):
                return self.head.pack(len(samples)) + self._items_layout(len(samples)).pack(*flat)
        return super().encode(msg, E)

    def decode(self, payload: bytes) -> Any:
        n = payload[0] if payload else 0
        if 1 <= n <= X.TELEMETRY_N_MAX and len(payload) == self.head.size + n * self.item.size:
            flat = self._items_layout(n).unpack_from(payload, self.head.size)
            cols: list[Any] = list(map(flat.__getitem__, _SLICES))
            if _columns_ok(cols):
                for k, member in _MEMBERS:
                    cols[k] = map(member, cols[k])
                return Telemetry(tuple(map(TelemetrySample, *cols)))
        return super().decode(payload)


class RealItemsArray(Array):
    """An Array whose items are all Real rows (DriveHorizon's elements): the head goes the
    generic way, the items are checked a column at once, as Telemetry's are. Anything wrong
    goes to the generic path, which names the field."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        rows = self.item_record.fields
        assert all(isinstance(r, Real) for r in rows), self.item_record.cls
        self._row = operator.attrgetter(*(r.name for r in rows))
        self._bounds = tuple((r.lo, r.hi, r.lo_open) for r in rows)
        self._w = len(rows)
        self._slices = tuple(slice(k, None, self._w) for k in range(self._w))

    def items_ok(self, flat: list | tuple) -> bool:
        """Flat rows that are all finite and inside their fields' ranges."""
        return self._ok(flat)

    def _ok(self, flat: list | tuple) -> bool:
        if not _all_finite(flat):
            return False
        for s, (lo, hi, lo_open) in zip(self._slices, self._bounds):
            c = flat[s]
            if min(c) < lo or max(c) > hi or (lo_open and min(c) == lo):
                return False
        return True

    def encode(self, msg: Any, E: Errors) -> bytes:
        items = getattr(msg, self.attr, None)
        if type(msg) is self.cls and type(items) is tuple \
                and set(map(type, items)) == {self.item_record.cls}:
            payload = self.encode_flat(msg, list(chain.from_iterable(map(self._row, items))), E)
            if payload is not None:
                return payload
        return super().encode(msg, E)

    def encode_flat(self, head: Any, flat: list, E: Errors) -> bytes | None:
        """``head``'s fields (its own items ignored) and the items as flat rows; None when
        the items are not all well-formed (the generic path then names the bad one)."""
        n, rest = divmod(len(flat), self._w)
        if rest or not self.count_min <= n <= self.count_max \
                or set(map(type, flat)) != _FLOAT or not self._ok(flat):
            return None
        return _packed_head(self, head, n, E) + self._items_layout(n).pack(*flat)

    def columns(self, payload: bytes) -> tuple[dict, tuple] | None:
        """The head's fields and the items as columns (one tuple per field), checked; None
        when anything is wrong (``decode`` then names it). A drive's hot path reads these and
        builds no item objects."""
        if len(payload) < self.head.size:
            return None
        values = self.head.unpack_from(payload)
        n = values[-1]
        if not (self.count_min <= n <= self.count_max
                and len(payload) == self.head.size + n * self.item.size):
            return None
        flat = self._items_layout(n).unpack_from(payload, self.head.size)
        if not self._ok(flat):
            return None
        it = iter(values)
        try:
            head = {f.name: f.take(it, DECODING) for f in self.record.fields}
        except DecodeError:
            return None
        return head, tuple(map(flat.__getitem__, self._slices))

    def decode(self, payload: bytes) -> Any:
        taken = self.columns(payload)
        if taken is not None:
            head, cols = taken
            msg = self.cls(**head, **{self.attr: tuple(map(self.item_record.cls, *cols))})
            if self.record.check is None:
                return msg
            try:
                self.record.check(msg, DECODING)
                return msg
            except DecodeError:
                pass
        return super().decode(payload)


class RowItemsArray(Array):
    """An Array whose items are rows of Real, Int, Micro and Flags fields (DriveHorizonFeedback's
    samples, a drive's answer at every exchange): the head goes the generic way, the items are
    checked and converted a column at once. Anything wrong goes to the generic path, which
    names the field; both paths give the same bytes and the same messages."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        rows = self.item_record.fields
        assert self.item_record.check is None, self.item_record.cls
        assert all(isinstance(r, (Real, Int, Micro, Flags)) for r in rows), self.item_record.cls
        assert self.head.format.endswith("B"), "the count is the head's last byte"
        self._rows = rows
        self._row = operator.attrgetter(*(r.name for r in rows))
        self._w = len(rows)
        self._slices = tuple(slice(k, None, self._w) for k in range(self._w))
        self._masks = {k: sum(f.value for f in r.cls) for k, r in enumerate(rows)
                       if isinstance(r, Flags)}
        self._members = {k: _Members(r.cls).__getitem__ for k, r in enumerate(rows)
                         if isinstance(r, Flags)}

    def _decoded(self, cols: list) -> list | None:
        """The wire's columns as the items' values, or None when one is out of its range."""
        for k, r in enumerate(self._rows):
            c = cols[k]
            if isinstance(r, Real):
                if not _all_finite(c) or min(c) < r.lo or max(c) > r.hi \
                        or (r.lo_open and min(c) == r.lo):
                    return None
            elif isinstance(r, Int):
                if min(c) < r.lo or max(c) > r.hi:
                    return None
            elif isinstance(r, Micro):
                limit = round(r.max_abs * 1e6)
                if min(c) < -limit or max(c) > limit:
                    return None
                cols[k] = [v / 1e6 for v in c]
            else:
                if min(c) < 0 or _bits(c) & ~self._masks[k]:
                    return None
                cols[k] = map(self._members[k], c)
        return cols

    def _encoded(self, cols: list) -> list | None:
        """The items' columns as wire values, or None when one is not well-formed."""
        for k, r in enumerate(self._rows):
            c = cols[k]
            types = set(map(type, c))
            if isinstance(r, (Real, Micro)):
                lo, hi = (r.lo, r.hi) if isinstance(r, Real) else (-r.max_abs, r.max_abs)
                if types != _FLOAT or not _all_finite(c) or min(c) < lo \
                        or max(c) > hi or (isinstance(r, Real) and r.lo_open and min(c) == lo):
                    return None
                if isinstance(r, Micro):
                    cols[k] = [round(v * 1e6) for v in c]
            elif isinstance(r, Int):
                if types != _INTEGER or min(c) < r.lo or max(c) > r.hi:
                    return None
            else:
                if not types <= {int, r.cls} or min(c) < 0 or _bits(c) & ~self._masks[k]:
                    return None
                cols[k] = list(map(int, c))
        return cols

    def encode(self, msg: Any, E: Errors) -> bytes:
        items = getattr(msg, self.attr, None)
        if type(msg) is self.cls and isinstance(items, tuple) \
                and 1 <= len(items) <= self.count_max and self.count_min <= len(items) \
                and set(map(type, items)) == {self.item_record.cls}:
            n = len(items)
            flat = list(chain.from_iterable(map(self._row, items))) if self._w > 1 \
                else [self._row(i) for i in items]
            cols = self._encoded(list(map(flat.__getitem__, self._slices)))
            if cols is not None:
                return _packed_head(self, msg, n, E) + \
                    self._items_layout(n).pack(*chain.from_iterable(zip(*cols)))
        return super().encode(msg, E)

    def decode(self, payload: bytes) -> Any:
        n = payload[self.head.size - 1] if len(payload) >= self.head.size else -1
        if 1 <= n and self.count_min <= n <= self.count_max \
                and len(payload) == self.head.size + n * self.item.size:
            flat = self._items_layout(n).unpack_from(payload, self.head.size)
            cols = self._decoded(list(map(flat.__getitem__, self._slices)))
            if cols is not None:
                it = iter(self.head.unpack_from(payload))
                try:
                    head = {f.name: f.take(it, DECODING) for f in self.record.fields}
                    msg = self.cls(**head, **{self.attr: tuple(map(self.item_record.cls, *cols))})
                    if self.record.check is not None:
                        self.record.check(msg, DECODING)
                    return msg
                except DecodeError:
                    pass
        return super().decode(payload)


def _packed_head(shape: Array, msg: Any, n: int, E: Errors) -> bytes:
    """The head of ``shape`` for ``msg`` (its own fields, checked, and the count ``n``), once
    a fast path has found the items well-formed; the message's cross-field check run too."""
    out: list = []
    for f in shape.record.fields:
        f.put(getattr(msg, f.name), E, out)
    out.append(n)
    if shape.record.check is not None:
        shape.record.check(msg, E)
    return shape.head.pack(*out)


def _all_finite(values: list | tuple) -> bool:
    """Every value finite, told by their sum: a NaN or an infinity makes it non-finite. Values
    inside any field's range never sum beyond a float's (GAIN_MAX, the widest, is 1e12), so a
    sum that overflows comes only from values the range check refuses anyway."""
    return math.isfinite(sum(values))


def _bits(column: Any) -> int:
    mask = 0
    for f in set(column):
        mask |= f
    return mask
