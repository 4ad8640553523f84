"""Telemetry's hot path: the same rules as the generic Array shape, checked per column.

At 2.5 kHz the loop encodes one Telemetry every N cycles, so it must be cheap. The fast path
checks whole columns at once (min/max, isfinite via map); whenever it finds anything wrong it
hands the message to the generic path, which finds the field and raises the precise error.
"""
import math
import operator
from typing import Any

from arcdrive.protocol import limits as X
from arcdrive.protocol.checks import Errors
from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.messages import Telemetry, TelemetrySample
from arcdrive.protocol.shapes import Array

_W = 8  # wire values per sample
_FLAG_MASK = 0
for _f in SampleFlags:
    _FLAG_MASK |= _f.value
# (column, lo, hi) of the float columns, as in payloads.SAMPLE
_REAL_COLUMNS = ((1, 0.0, X.TIME_MAX_S), (2, -X.POSITION_MAX_M, X.POSITION_MAX_M),
                 (3, -X.POSITION_MAX_M, X.POSITION_MAX_M), (4, -X.ERROR_MAX_M, X.ERROR_MAX_M),
                 (5, -X.VOLTAGE_MAX_V, X.VOLTAGE_MAX_V), (6, -X.P_MAX, X.P_MAX))
_FLAGS: dict[int, SampleFlags] = {}


def _columns_ok(flat: list | tuple) -> bool:
    for col, lo, hi in _REAL_COLUMNS:
        c = flat[col::_W]
        if not all(map(math.isfinite, c)) or min(c) < lo or max(c) > hi:
            return False
    cycles, flags = flat[0::_W], flat[7::_W]
    if min(cycles) < 0 or max(cycles) > 0xFFFF_FFFF or min(flags) < 0:
        return False
    mask = 0
    for f in set(flags):
        mask |= f
    times = flat[1::_W]
    return not mask & ~_FLAG_MASK and all(map(operator.lt, times, times[1:]))


def _flags(v: int) -> SampleFlags:
    f = _FLAGS.get(v)
    if f is None:
        f = _FLAGS[v] = SampleFlags(v)
    return f


class TelemetryArray(Array):
    def encode(self, msg: Any, E: Errors) -> bytes:
        samples = getattr(msg, "samples", None)
        if type(msg) is Telemetry and type(samples) is tuple \
                and 1 <= len(samples) <= X.TELEMETRY_N_MAX:
            flat: list = []
            ext = flat.extend
            for s in samples:
                if type(s) is not TelemetrySample:
                    break
                ext((s.cycle, s.t_s, s.y_d_m, s.y_m, s.e_m, s.u_v, s.p_m_s, s.flags))
            else:
                if all(type(v) is float for v in flat[1::_W] + flat[2::_W] + flat[3::_W]
                       + flat[4::_W] + flat[5::_W] + flat[6::_W]) \
                        and all(type(v) is int or isinstance(v, SampleFlags)
                                for v in flat[0::_W] + flat[7::_W]) and _columns_ok(flat):
                    return self.head.pack(len(samples)) + self._items_layout(len(samples)).pack(*flat)
        return super().encode(msg, E)

    def decode(self, payload: bytes) -> Any:
        n = payload[0] if payload else 0
        if 1 <= n <= X.TELEMETRY_N_MAX and len(payload) == self.head.size + n * self.item.size:
            flat = self._items_layout(n).unpack_from(payload, self.head.size)
            if _columns_ok(flat):
                return Telemetry(tuple(
                    TelemetrySample(*flat[i:i + 7], _flags(flat[i + 7]))
                    for i in range(0, n * _W, _W)))
        return super().decode(payload)


