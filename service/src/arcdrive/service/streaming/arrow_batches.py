"""The daemon's Arrow IPC recording, one record batch per telemetry batch, each with a CRC32.

Every batch carries ``crc32`` in its custom metadata: ``zlib.crc32`` of the batch as
``RecordBatch.serialize()`` writes it without that metadata, so a reader recomputes it from
the batch it decoded. The file is an ordinary Arrow IPC stream (``pyarrow.ipc.open_stream``,
polars and pandas read it and ignore the metadata).

``read_batches`` reads one message at a time and checks each batch: a batch that does not
decode or whose checksum differs is reported (byte offset, why) and left out, and reading
goes on at the next message, found by its IPC continuation marker. A batch cut short at the
end (what a kill -9 leaves) is reported too, as such.
"""
from __future__ import annotations

import io
import zlib
from collections.abc import Iterator
from typing import Any

from arcdrive.runtime import recording

CRC_KEY = "crc32"
_MARKER = b"\xff\xff\xff\xff"          # every IPC message starts with it (Arrow ≥ 0.15)
_END = _MARKER + b"\0\0\0\0"           # end of stream


def crc32(batch: Any) -> int:
    return zlib.crc32(batch.serialize())


class Encoder:
    """The stream's header (its schema), then each batch's bytes with its checksum."""

    def __init__(self) -> None:
        import pyarrow as pa
        self.pa = pa
        self.schema = recording.arrow_schema(pa)
        self._buf = io.BytesIO()
        self._writer = pa.ipc.new_stream(self._buf, self.schema)
        self._header = self.schema.serialize().to_pybytes()

    def header(self) -> bytes:
        return self._header

    def batch(self, seq: int, samples) -> bytes:
        rb = self.pa.record_batch(recording.arrow_columns(seq, samples), schema=self.schema)
        self._writer.write_batch(rb, custom_metadata={CRC_KEY: str(crc32(rb))})
        data = self._buf.getvalue()
        self._buf.seek(0)
        self._buf.truncate()
        # the writer puts the schema before its first batch: the file has it already
        return data[len(self._header):] if data.startswith(self._header) else data


def read_batches(data: bytes, damaged: list[str]) -> Iterator[Any]:
    """The record batches of a recording that decode and whose checksum holds (a batch
    without one, from an older recorder, is taken unchecked); ``damaged`` gets one line per
    batch left out."""
    import pyarrow as pa
    failures = (pa.ArrowException, OSError, ValueError, StopIteration)
    reader = pa.BufferReader(data)
    try:
        pa.ipc.read_schema(pa.ipc.read_message(reader))
    except failures as err:
        damaged.append(f"byte 0: the stream's schema does not decode ({err}); nothing read")
        return
    header = data[:reader.tell()]
    pos = reader.tell()
    checked = False                    # a batch had a CRC32: every later one must have one
    while pos < len(data) and data[pos:pos + 8] != _END:
        why, end, batch = "", pos, None
        try:
            reader.seek(pos)
            pa.ipc.read_message(reader)
            end = reader.tell()
            batch, meta = pa.ipc.open_stream(header + data[pos:end]) \
                .read_next_batch_with_custom_metadata()
        except failures as err:
            why = f"does not decode ({str(err).splitlines()[0][:120]})"
        if batch is not None:
            want = dict(meta or {}).get(CRC_KEY.encode())
            if want is None and checked:
                why = "has no CRC32 where the batches before it have one (its metadata differs)"
            elif want is not None and (not want.isdigit() or int(want) != crc32(batch)):
                why = f"its CRC32 differs (recorded {want.decode(errors='replace')}, read {crc32(batch)})"
            checked = checked or want is not None
        if not why:
            yield batch
            pos = end
            continue
        if batch is not None and (end == len(data) or data[end:end + 4] == _MARKER):
            nxt = end                          # the framing held: only the contents differ
        else:
            nxt = data.find(_MARKER, pos + 4)
        if nxt < 0:
            damaged.append(f"byte {pos}: the last batch is cut short "
                           f"({len(data) - pos} bytes; what a kill leaves)")
            return
        damaged.append(f"byte {pos}: a batch {why}; left out, read on from byte {nxt}")
        pos = nxt
