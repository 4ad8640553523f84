"""Every message survives encode → decode unchanged, and accepted bytes are canonical."""
from hypothesis import given, settings
from hypothesis import strategies as st

from protocol_strategies import EMPTY, MESSAGES, any_message, seqs

from arcdrive.protocol import codec
from arcdrive.protocol.payloads import CODECS

FUZZ = settings(max_examples=10_000, deadline=None)


@FUZZ
@given(any_message, seqs)
def test_every_message_round_trips(msg, seq):
    data = codec.encode(msg, seq)
    seq2, msg2 = codec.decode(data)
    assert (seq2, msg2) == (seq, msg)
    assert type(msg2) is type(msg)
    assert codec.encode(msg2, seq2) == data


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_each_message_type_has_a_strategy_and_round_trips(data):
    for name, strategy in MESSAGES.items():
        msg = data.draw(strategy, label=name)
        assert codec.decode(codec.encode(msg, 5)).message == msg


def test_strategies_cover_every_message_type():
    covered = {name for name in MESSAGES if name != "empty"} | {type(e).__name__ for e in EMPTY}
    assert covered == {c.cls.__name__ for c in CODECS.values()}
