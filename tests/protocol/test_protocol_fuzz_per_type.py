"""10,000 seeded mutations of a valid message of every type, so each payload decoder (not only
the shared entry point) meets 10,000 hostile inputs in CI. Seeded, so a failure reproduces."""
import random

import pytest

from arcdrive.protocol import codec, samples
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.header import HEADER

CASES_PER_TYPE = 10_000


def _mutate(rng: random.Random, data: bytearray) -> bytes:
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(5)
        if op == 0 and data:                                   # flip one bit
            i = rng.randrange(len(data))
            data[i] ^= 1 << rng.randrange(8)
        elif op == 1 and data:                                 # overwrite one byte
            data[rng.randrange(len(data))] = rng.randrange(256)
        elif op == 2 and data:                                 # truncate
            del data[rng.randrange(len(data)):]
        elif op == 3:                                          # append junk
            data += bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
        elif len(data) >= HEADER.size:                         # make the length field agree
            data[2:4] = min(len(data) - HEADER.size, 0xFFFF).to_bytes(2, "little")
    return bytes(data)


@pytest.mark.parametrize("name, message", sorted(samples.all_messages().items()))
def test_every_decoder_rejects_mutations_with_its_own_error(name, message):
    valid = codec.encode(message, seq=12345)
    rng = random.Random(name)
    accepted = rejected = 0
    for _ in range(CASES_PER_TYPE):
        data = _mutate(rng, bytearray(valid))
        try:
            seq, msg = codec.decode(data)
        except DecodeError as err:
            assert str(err)
            rejected += 1
            continue
        assert codec.encode(msg, seq) == data, "accepted bytes must be canonical"
        accepted += 1
    assert accepted + rejected == CASES_PER_TYPE
    assert rejected > 0                      # the mutations really reach the validation
