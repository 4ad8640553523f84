"""Each batch of the daemon's Arrow recording carries a CRC32: a single bit flipped anywhere in
a batch is reported (the file, the byte, why) and that batch alone is left out; the batches
after it are read. Without the CRC, 26 of 30 flips read back as other values without a word."""
from __future__ import annotations

import random

import pyarrow as pa
import pytest

from arcdrive.protocol import messages as m
from arcdrive.service.streaming.arrow_batches import CRC_KEY
from arcdrive.service.streaming.outbox import Item
from arcdrive.service.streaming.recorder import Recorder
from arcdrive.service.streaming.recording_files import read_recording

BATCHES, N = 6, 50


def record(tmp_path):
    rec = Recorder("x", tmp_path / "x.arrow")
    for k in range(BATCHES):
        samples = tuple(m.TelemetrySample(c, c * 4e-4, 1e-3 * c, 1e-3 * c + 1e-6, 1e-6, 0.5, 0.0)
                        for c in range(k * N, (k + 1) * N))
        rec.deliver(Item("telemetry", "x", m.Telemetry(samples)), b"", k)
    rec.close()
    return rec.path


def boundaries(data: bytes) -> list[int]:
    """Where each message starts (schema first), as pyarrow frames them."""
    reader, out = pa.BufferReader(data), []
    while reader.tell() < len(data):
        out.append(reader.tell())
        pa.ipc.read_message(reader)
    return out + [len(data)]


def test_a_clean_recording_reads_whole_and_is_a_plain_arrow_stream(tmp_path):
    path = record(tmp_path)
    damaged = []
    cols = read_recording(path, damaged)
    assert damaged == [] and cols["cycle"] == list(range(BATCHES * N))
    reader = pa.ipc.open_stream(path.read_bytes())          # any Arrow reader takes it
    batch, meta = reader.read_next_batch_with_custom_metadata()
    assert set(meta) == {CRC_KEY.encode()} and batch.num_rows == N


@pytest.mark.parametrize("seed", range(30))
def test_one_flipped_bit_in_a_batch_is_reported_and_only_that_batch_is_lost(tmp_path, seed):
    path = record(tmp_path)
    data = bytearray(path.read_bytes())
    starts = boundaries(bytes(data))
    rng = random.Random(seed)
    hit = rng.randrange(1, BATCHES + 1)                     # a batch message, not the schema
    byte = rng.randrange(starts[hit], starts[hit + 1])
    data[byte] ^= 1 << rng.randrange(8)
    clean = read_recording(path)
    path.write_bytes(bytes(data))
    damaged = []
    cols = read_recording(path, damaged)
    if not damaged:
        # a flip in padding or in a field the decoder does not use: what is read is exactly
        # what was written (the CRC is over the batch as decoded), so nothing was altered
        assert cols == clean, f"bit {byte} flipped: values changed without a word"
        return
    lost = set(range((hit - 1) * N, hit * N))
    kept = [c for c in range(BATCHES * N) if c not in lost]
    assert all(str(path) in line for line in damaged)
    assert damaged[0].startswith(f"{path}: byte {starts[hit]}: "), damaged
    # what is read is exactly the other batches: no batch after the flip is lost, none altered
    assert cols["cycle"] == kept, (damaged, len(cols["cycle"]))
    assert cols["y_m_m" if "y_m_m" in cols else "y_m"] == [1e-3 * c + 1e-6 for c in kept]


def test_a_batch_cut_short_at_the_end_is_reported_as_such(tmp_path):
    path = record(tmp_path)
    data = path.read_bytes()
    path.write_bytes(data[:-100])
    damaged = []
    cols = read_recording(path, damaged)
    assert cols["cycle"] == list(range((BATCHES - 1) * N))
    assert len(damaged) == 1 and "the last batch is cut short" in damaged[0], damaged
