"""What a reader of the safety key picks from a batch of pending payloads: the strongest
well-formed stop, found on first bytes among a flood of others, with the seq and session that
identify it; a malformed stop lets the next one in."""
from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import MessageType
from arcdrive.protocol.safety import SafetyCommand, StopQueues, decode_stop, rank, strongest

O = m.Origin(0x5AFE, 0xC0FFEE)


def test_an_emergency_stop_among_a_flood_of_others_wins():
    others = [codec.encode(m.ResetEstimates(O), s) for s in range(1000)]
    stops = [codec.encode(m.Stop(O), 2000 + s) for s in range(50)]
    estop = codec.encode(m.EmergencyStop(m.Origin(0, 42)), 7)
    batch = strongest(others[:600] + stops + [estop, b"", b"\x00junk"] + others[600:]
                      + [codec.encode(m.Disable(O), 9)])
    assert batch.strongest == SafetyCommand(MessageType.EMERGENCY_STOP, 7, 42)
    assert batch.read == 1000 + 50 + 3 + 1
    assert batch.refused == 1002 and batch.skipped == 51


def test_within_a_kind_the_first_to_arrive_wins_and_a_malformed_stop_lets_the_next_in():
    bad = codec.encode(m.EmergencyStop(O), 1)[:-1]         # its first byte says EmergencyStop
    first, second = codec.encode(m.Disable(m.Origin(0, 1)), 5), codec.encode(m.Disable(O), 6)
    batch = strongest([bad, first, second])
    assert batch.strongest == SafetyCommand(MessageType.DISABLE, 5, 1)
    assert batch.refused == 1 and batch.skipped == 1


def test_no_stop_in_a_batch():
    batch = strongest([codec.encode(m.Enable(O), 1), b"\x00"])
    assert batch.strongest is None and batch.refused == 2 and batch.read == 2


def test_rank_and_decode_stop():
    assert rank(codec.encode(m.EmergencyStop(O), 1)) > rank(codec.encode(m.Disable(O), 1)) \
        > rank(codec.encode(m.Stop(O), 1)) > rank(codec.encode(m.Enable(O), 1)) == rank(b"") == 0
    assert decode_stop(codec.encode(m.Enable(O), 3)) is None
    assert decode_stop(codec.encode(m.Stop(O), 3)) == SafetyCommand(MessageType.STOP, 3, O.session_id)


def test_stop_queues_keep_every_kind_apart_from_the_flood_and_hand_the_strongest_first():
    q = StopQueues(kept=3, others_kept=2)
    other = codec.encode(m.ResetEstimates(O), 1)
    stops = [codec.encode(m.Stop(O), s) for s in range(10, 15)]
    disable, estop = codec.encode(m.Disable(O), 20), codec.encode(m.EmergencyStop(O), 21)
    offered = [q.offer(p) for p in [other] * 5000 + stops[:2] + [estop] + stops[2:]
               + [disable, b""] + [other] * 5000]
    assert sum(offered) == 7 and q.arrived == 10_008
    # no number of others pushes a stop out; within a kind the newest `kept` stay
    assert q.take() == [estop, disable] + stops[2:]
    assert list(q.others) == [other, other] and q.take() == []
