"""Random and mutated bytes: decoders raise only the library's own DecodeError, never
anything else, and whatever they accept re-encodes to exactly the same bytes."""
from hypothesis import given, settings
from hypothesis import strategies as st

from protocol_strategies import any_message, seqs

from arcdrive.protocol import codec
from arcdrive.protocol.can import cia402, frames
from arcdrive.protocol.enums import MessageType
from arcdrive.protocol.errors import DecodeError
from arcdrive.protocol.header import HEADER, SCHEMA_VERSION

FUZZ = settings(max_examples=10_000, deadline=None)


def decode_or_reject(data: bytes) -> None:
    try:
        seq, msg = codec.decode(data)
    except DecodeError as err:
        assert str(err), "a DecodeError must say what was wrong"
        return
    assert codec.encode(msg, seq) == bytes(data), "accepted bytes must be canonical"


@FUZZ
@given(st.binary(max_size=300))
def test_random_bytes(data):
    decode_or_reject(data)


@FUZZ
@given(st.sampled_from(list(MessageType)), st.binary(max_size=400), seqs)
def test_random_payload_behind_a_valid_header(type_id, payload, seq):
    decode_or_reject(HEADER.pack(type_id, SCHEMA_VERSION, len(payload), seq) + payload)


@st.composite
def mutated(draw):
    data = bytearray(codec.encode(draw(any_message), draw(seqs)))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["flip", "set", "cut", "grow", "fix_len"]))
        if op in ("flip", "set") and data:
            i = draw(st.integers(0, len(data) - 1))
            data[i] = data[i] ^ (1 << draw(st.integers(0, 7))) if op == "flip" \
                else draw(st.integers(0, 255))
        elif op == "cut" and data:
            del data[draw(st.integers(0, len(data) - 1)):]
        elif op == "grow":
            data += draw(st.binary(min_size=1, max_size=16))
        elif op == "fix_len" and len(data) >= HEADER.size:  # get past the length check
            data[2:4] = min(len(data) - HEADER.size, 0xFFFF).to_bytes(2, "little")
    return bytes(data)


@FUZZ
@given(mutated())
def test_mutated_valid_messages(data):
    decode_or_reject(data)


@FUZZ
@given(st.binary(max_size=12))
def test_can_decoders_random_bytes(data):
    for decode, encode in ((frames.decode_rpdo1, frames.encode_rpdo1),
                           (frames.decode_tpdo1, frames.encode_tpdo1),
                           (frames.decode_emcy, frames.encode_emcy)):
        try:
            msg = decode(data)
        except DecodeError:
            continue
        assert encode(msg) == data


@FUZZ
@given(st.integers(0, 0xFFFF))
def test_state_of_any_statusword(sw):
    try:
        state = cia402.state_of(sw)
    except DecodeError:
        return
    assert cia402.state_of(cia402.statusword(state)) is state
