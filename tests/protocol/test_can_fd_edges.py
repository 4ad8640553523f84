"""The edges of the split exchange on CAN FD (protocol.can.fd): frame lengths, the limits of a
horizon and of an answer, when the master sends a horizon whole, how long it remembers the
y_d it sent, and every refusal of the receivers (counted, changing nothing, a good message
afterwards still taken). test_can_fd.py holds the ordinary runs."""
import dataclasses
import struct

import pytest
from test_can_fd import GAINS, NEAR, as_wire, frame, per, reference, send

from arcdrive.protocol.can import fd
from arcdrive.protocol.can.horizon import HorizonFrame
from arcdrive.protocol.enums import DriveSampleFlags, Fault
from arcdrive.protocol.errors import DecodeError, EncodeError, WrongLength
from arcdrive.protocol.messages.horizon import (
    BACKFILL_MAX, DriveHorizon, DriveHorizonFeedback, DriveSample, HorizonGains)

OFF = 1.3e-9            # a y_d this far off the 5 nm grid crosses the bus as its step


# ---- helpers ----------------------------------------------------------------------------------

def head_of(data: bytes) -> tuple:
    """The HZ_HEAD values of a frame: seq, controlword, sync, ack, start, count, fresh, tail,
    basis."""
    return fd.HZ_HEAD.unpack_from(data)[:9]


def hz_head(sync: int, count: int, fresh: int, tail: int, basis: int) -> bytes:
    """An HZ_HEAD frame written by hand (seq = sync mod 2¹⁶, controlword 15, ack 0, start 1)."""
    return fd._pad(fd.HZ_HEAD.pack(sync & 0xFFFF, 15, sync, 0, 1, count, fresh, tail, basis,
                                   fd.LAYOUT))


def hz_elements(offset: int, rows: list[list[float]], n: int | None = None) -> bytes:
    """An HZ_ELEMENTS frame written by hand: ``rows`` from ``offset``, announcing ``n`` of them
    (all by default), padded to the frame's length."""
    body = b"".join(fd.ELEMENT.pack(round(r[0] / fd.Y_STEP_M), *r[1:]) for r in rows)
    return fd._pad(fd.HZ_ELEMENTS.pack(offset, len(rows) if n is None else n) + body,
                   fd.ELEMENTS_FRAME)


def fb_samples(index: int, rows: list[tuple], n: int | None = None) -> bytes:
    """An FB_SAMPLES frame written by hand: rows (SYNC − first, position, y_d steps, u µV,
    flags) from ``index``, announcing ``n`` of them (all by default)."""
    body = b"".join(fd.SAMPLE.pack(*r) for r in rows)
    return fd._pad(fd.FB_SAMPLES.pack(index, len(rows) if n is None else n) + body,
                   fd.SAMPLES_FRAME)


def one(n: int, y: float, keep: int = 0) -> HorizonFrame:
    """A horizon of the single element of SYNC n, its y_d ``y``."""
    head = DriveHorizon(seq=n & 0xFFFF, controlword=15, sync=n, ack=0, start=1, gains=GAINS,
                        elements=())
    return HorizonFrame(head, [y, 0.0, 0.0, 0.0, 0.0], keep)


def off_grid(fr: HorizonFrame, by: float = OFF) -> HorizonFrame:
    """``fr`` with every y_d moved ``by`` (within its 5 nm step)."""
    flat = list(fr.flat)
    for i in range(0, len(flat), 5):
        flat[i] += by
    return fr._replace(flat=flat)


def steps(y: float) -> int:
    return round(y / fd.Y_STEP_M)


def grid(y: float) -> float:
    return steps(y) * fd.Y_STEP_M


def fed(gains: HorizonGains = GAINS) -> fd.HorizonReceiver:
    """A drive's receiver that holds both HZ_GAINS parts of ``gains``."""
    r = fd.HorizonReceiver()
    for data in fd.gains_frames(gains):
        r.on_gains(data)
    return r


def whole_at_100(r: fd.HorizonReceiver, count: int = 16) -> fd.HorizonSender:
    """The whole horizon of reference 1 from SYNC 100 (``count`` elements) sent to ``r`` and
    taken; the sender that sent it."""
    s = fd.HorizonSender()
    taken, _ = send(s, r, frame(100, count, 0, 1))
    assert taken is not None and len(taken[1]) == count
    return s


def feedback(n: int, first: int = 1000, step: int = 1, **kw) -> DriveHorizonFeedback:
    """An answer with n samples from SYNC ``first``, one every ``step`` SYNCs."""
    samples = tuple(DriveSample(first + step * i, i, 1000 * i * fd.Y_STEP_M, 0.25 * i,
                                DriveSampleFlags.ENABLED) for i in range(n))
    last = samples[-1].sync if samples else first
    args = dict(seq=7, statusword=0x0627, position_counts=-3, sync=last + 1, held=200,
                start=0, faults=Fault.NONE, samples=samples)
    return DriveHorizonFeedback(**{**args, **kw})


def answered(r: fd.AnswerReceiver, frames: list[bytes]):
    """What ``r`` returns for the last of an answer's frames (head first)."""
    got = r.on_head(frames[0])
    for data in frames[1:]:
        assert got is None
        got = r.on_samples(data)
    return got


# ---- lengths and the module's helpers ---------------------------------------------------------

def test_fd_length_is_the_shortest_can_fd_length_that_holds_n_bytes():
    """0 … 8 bytes are their own length; above, the next of 12, 16, 20, 24, 32, 48, 64."""
    want = {0: 0, 1: 1, 8: 8, 9: 12, 12: 12, 13: 16, 21: 24, 25: 32, 33: 48, 48: 48, 49: 64,
            64: 64}
    assert {n: fd.fd_length(n) for n in want} == want
    assert all(fd.fd_length(n) in fd.FD_LENGTHS and fd.fd_length(n) >= n for n in range(65))


def test_more_than_64_bytes_are_an_encode_error_naming_the_size():
    with pytest.raises(EncodeError, match=r"^65 bytes do not fit one CAN FD frame \(at most 64\)$"):
        fd.fd_length(65)


def test_pad_fills_up_to_the_next_can_fd_length_with_zeros():
    """Nothing pads to nothing; ``size`` asks for the length of a fuller frame."""
    assert fd._pad(b"") == b""
    assert fd._pad(b"abc") == b"abc" and fd._pad(b"\1" * 8) == b"\1" * 8   # 0 … 8: their own
    assert fd._pad(b"\1" * 9) == b"\1" * 9 + bytes(3)
    assert fd._pad(b"a", 20) == b"a" + bytes(19)
    assert fd._pad(b"a" * 30, 20) == b"a" * 30 + bytes(2)


def test_a_short_frame_is_a_wrong_length_naming_the_frame_and_both_sizes():
    with pytest.raises(WrongLength, match=r"^HZ_HEAD frame has 3 data bytes; at least 43 are needed$"):
        fd._need(b"abc", fd.HZ_HEAD.size, "HZ_HEAD")
    fd._need(bytes(fd.HZ_HEAD.size), fd.HZ_HEAD.size, "HZ_HEAD")     # exactly enough


def test_part_needs_its_layout_its_items_and_its_head():
    """(first, n) of a frame of n items; too short for its layout or for the n items it
    announces, or without the head of its message: refused, with the frame's name."""
    head = (0,) * 9
    two_of_three = fd.HZ_ELEMENTS.pack(6, 3) + bytes(2 * fd.ELEMENT.size)
    with pytest.raises(WrongLength, match=r"^HZ_ELEMENTS frame has 44 data bytes; at least 64 are"):
        fd._part(two_of_three, fd.HZ_ELEMENTS, fd.ELEMENT, "HZ_ELEMENTS", head)
    with pytest.raises(WrongLength, match=r"^FB_SAMPLES frame has 1 data bytes; at least 2 are"):
        fd._part(b"\0", fd.FB_SAMPLES, fd.SAMPLE, "FB_SAMPLES", head)
    assert fd._part(fd.HZ_ELEMENTS.pack(6, 2) + bytes(40), fd.HZ_ELEMENTS, fd.ELEMENT,
                    "HZ_ELEMENTS", head) == (6, 2)
    with pytest.raises(DecodeError, match=r"^HZ_ELEMENTS without its HZ_HEAD$"):
        fd._part(fd.HZ_ELEMENTS.pack(0, 1) + bytes(20), fd.HZ_ELEMENTS, fd.ELEMENT,
                 "HZ_ELEMENTS", None)
    with pytest.raises(DecodeError, match=r"^FB_SAMPLES without its FB_HEAD$"):
        fd._part(fd.FB_SAMPLES.pack(0, 1) + bytes(fd.SAMPLE.size), fd.FB_SAMPLES, fd.SAMPLE, "FB_SAMPLES",
                 None)


def test_each_kind_of_frame_has_one_length_however_few_items_it_carries():
    """Heads 48 bytes, gains, element and sample frames 64, a frame of one element or
    one sample padded to the length of a full one."""
    assert (fd.ELEMENTS_FRAME, fd.SAMPLES_FRAME) == (64, 62)
    gains, head, elements = fd.HorizonSender().frames(frame(100, 4, 0, 1))   # 3 + 1 elements
    assert [len(d) for d in gains] == [64, 64] and len(head) == 48
    assert [len(d) for d in elements] == [64, 64]
    assert elements[1][:4] == fd.HZ_ELEMENTS.pack(3, 1) and elements[1][24:] == bytes(40)
    assert [len(d) for d in fd.element_frames([0.0] * 5, [(0, 1)])] == [fd.ELEMENTS_FRAME]
    head_fb, *rows = fd.answer_frames(feedback(5))                     # 4 + 1 samples
    assert len(head_fb) == 48 and [len(d) for d in rows] == [64, 64]
    assert rows[1][:2] == fd.FB_SAMPLES.pack(4, 1) and rows[1][2 + fd.SAMPLE.size:] == bytes(47)


def test_gains_frames_carry_the_13_gains_in_order_then_a_zero():
    values = [float(getattr(GAINS, f.name)) for f in dataclasses.fields(HorizonGains)]
    a, b = fd.gains_frames(GAINS)
    assert fd.HZ_GAINS.unpack(a) == (0, *values[:7])
    assert fd.HZ_GAINS.unpack(b) == (1, *values[7:], 0.0)


# ---- HorizonSender: what a horizon may be ----------------------------------------------------

def test_a_new_sender_sends_its_first_horizon_whole_even_as_a_delta():
    s = fd.HorizonSender()
    assert s.whole_next is True and s.whole == 0
    gains, head, elements = s.frames(frame(100, 6, 3, 1))               # keep_from 3
    assert head_of(head)[5:] == (6, 6, 6, 100) and len(gains) == 2 and len(elements) == 2
    assert s.whole == 1 and s.whole_next is False


def test_a_horizon_of_one_element_goes_and_is_taken():
    """count 1, the least: one element frame; the drive takes the head as the master sent it
    (the message without elements, the element apart)."""
    s, r = fd.HorizonSender(), fd.HorizonReceiver()
    gains, head, elements = s.frames(frame(100, 1, 0, 1))
    assert head_of(head) == (100, 15, 100, 92, 1, 1, 1, 1, 100) and len(elements) == 1
    (msg, got), k = send(fd.HorizonSender(), r, frame(100, 1, 0, 1))
    assert k == 4 and r.malformed == r.incomplete == r.unfilled == 0
    assert msg == DriveHorizon(seq=100, controlword=15, sync=100, ack=92, start=1, gains=GAINS,
                               elements=())
    assert [list(e) for e in got] == [as_wire(reference(100, 1))]


def test_a_horizon_of_0xffff_elements_goes_and_one_more_is_refused():
    head = frame(100, 1, 0, 1).head
    _, hz, elements = fd.HorizonSender().frames(HorizonFrame(head, [0.0] * 5 * 0xFFFF))
    assert head_of(hz)[5:8] == (0xFFFF, 0xFFFF, 0xFFFF) and len(elements) == per(0xFFFF)
    with pytest.raises(EncodeError, match=r"^a horizon of 327680 values is not whole elements of 5$"):
        fd.HorizonSender().frames(HorizonFrame(head, [0.0] * 5 * 0x10000))


@pytest.mark.parametrize("values", [0, 4, 7, 11])
def test_a_horizon_not_of_whole_elements_is_an_encode_error(values):
    """No elements at all, or a part of one."""
    s = fd.HorizonSender()
    with pytest.raises(EncodeError, match=rf"^a horizon of {values} values is not whole elements"):
        s.frames(HorizonFrame(frame(100, 1, 0, 1).head, [0.0] * values))
    assert s.whole == 0 and s.whole_next


def test_a_head_field_beyond_hz_head_is_an_encode_error_and_changes_nothing():
    """DriveHorizon.seq is a u16 on the bus. The refused horizon is not recorded as sent: the
    next one still goes whole, with its gains, as the first, and no y_d of it is read back."""
    fr = frame(100, 1, 0, 1)
    s, r = fd.HorizonSender(), fd.HorizonReceiver()
    with pytest.raises(EncodeError, match=r"^DriveHorizon cannot go in HZ_HEAD: "):
        s.frames(off_grid(fr._replace(head=dataclasses.replace(fr.head, seq=0x10000))))
    assert (s.whole, s.whole_next) == (0, True)
    assert s.exact_y(100, steps(reference(100, 1)[0] + OFF)) == grid(reference(100, 1)[0] + OFF)
    (msg, elements), k = send(s, r, frame(108, NEAR, NEAR, 1))     # a delta, were it recorded
    assert s.whole == 1 and k == 2 + 1 + per(NEAR) and len(elements) == NEAR


# ---- HorizonSender: whole or a delta ----------------------------------------------------------

def after_whole(n: int, keep: int, count: int = NEAR):
    """The sender after a whole horizon of 16 from SYNC 100 (sent to SYNC 116), and the
    frames of the horizon of ``count`` from ``n`` with ``keep``."""
    s = fd.HorizonSender()
    s.frames(frame(100, NEAR, 0, 1))
    return s, s.frames(frame(n, count, keep, 1))


def test_keep_1_is_a_delta_of_one_fresh_element():
    """keep_from 1: the first element and those the drive was not sent (116 …) only."""
    s, (gains, head, elements) = after_whole(108, 1)
    assert head_of(head)[5:] == (16, 1, 8, 100) and s.whole == 1 and gains == []
    assert len(elements) == per(1) + per(8)


def test_a_kept_part_that_begins_where_the_drive_was_sent_to_is_a_delta():
    """SYNC 108 + keep 8 = 116, the end of what the drive was sent: nothing is missing."""
    s, (gains, head, elements) = after_whole(108, 8)
    assert head_of(head)[5:] == (16, 8, 8, 100) and s.whole == 1 and gains == []


def test_a_kept_part_that_begins_beyond_what_the_drive_was_sent_goes_whole():
    """SYNC 108 + keep 9 = 117: the drive was never sent SYNC 116's element."""
    s, (gains, head, elements) = after_whole(108, 9)
    assert head_of(head)[5:] == (16, 16, 16, 108) and s.whole == 2 and len(gains) == 2


def test_a_horizon_far_before_what_the_drive_was_sent_goes_whole():
    """A delta's horizon may end up to 0xFFFF SYNCs before the end of what the drive was sent;
    one SYNC further back, it goes whole."""
    far = 10 ** 6
    s = fd.HorizonSender()
    s.frames(frame(far, NEAR, 0, 1))                     # sent to far + 16
    n = far + NEAR - NEAR - 0xFFFF                       # end == n + count + 0xFFFF
    _, head, _ = s.frames(frame(n, NEAR, 8, 1))
    assert head_of(head)[5:] == (NEAR, 8, NEAR, far) and s.whole == 1
    _, head, _ = s.frames(frame(n - 1, NEAR, 8, 1))      # end == n - 1 + count + 0x10000
    assert head_of(head)[5:] == (NEAR, NEAR, NEAR, n - 1) and s.whole == 2


def test_an_answer_behind_the_last_256_horizons_is_held_against_none():
    """The sender keeps the ends of the last SENT_KEPT horizons: an answer of a SYNC before
    them asks for nothing, however few it holds; one of the oldest kept still does."""
    def sender(horizons: int) -> fd.HorizonSender:
        s = fd.HorizonSender()
        s.frames(frame(100, 250, 0, 1))
        for k in range(1, horizons):
            s.frames(frame(100 + 8 * k, NEAR, NEAR, 1))
        assert not s.whole_next
        return s

    s = sender(fd.SENT_KEPT)
    s.answered(100, held=0)
    assert s.whole_next
    s = sender(fd.SENT_KEPT + 1)
    s.answered(100, held=0)
    assert not s.whole_next


# ---- HorizonSender: the y_d it sent -----------------------------------------------------------

def test_exact_y_of_a_sync_never_sent_stays_on_the_grid():
    s = fd.HorizonSender()
    assert s.exact_y(7, 3) == 3 * fd.Y_STEP_M
    s.frames(one(10, 0.001 + OFF))
    assert s.exact_y(11, steps(0.001)) == grid(0.001)
    assert s.exact_y(10, steps(0.001) + 1) == (steps(0.001) + 1) * fd.Y_STEP_M
    assert s.exact_y(10, steps(0.001)) == 0.001 + OFF


def test_exact_y_holds_what_went_on_the_bus_only():
    """A delta's fresh and new far elements are recorded; the middle it left out keeps the y_d
    sent before, even where the master's horizon moved it within its step."""
    s = fd.HorizonSender()
    s.frames(off_grid(frame(100, NEAR, 0, 1)))                   # 100 … 115
    s.frames(off_grid(frame(104, NEAR, 4, 1), OFF + 1e-10))      # 104 … 107 and 116 … 119
    y = [reference(j, 1)[0] for j in range(100, 120)]
    assert steps(y[4] + OFF) == steps(y[4] + OFF + 1e-10)
    got = [s.exact_y(100 + i, steps(y[i] + OFF)) for i in range(20)]
    assert got[:4] == [v + OFF for v in y[:4]]
    assert got[4:8] == [v + OFF + 1e-10 for v in y[4:8]]          # fresh: the newest
    assert got[8:16] == [v + OFF for v in y[8:16]]                # left out: as sent before
    assert got[16:] == [v + OFF + 1e-10 for v in y[16:]]          # new far ones


def test_the_y_d_sent_are_forgotten_y_kept_syncs_after_each_pruning():
    """Every Y_KEPT SYNCs the sender drops the y_d of SYNCs more than Y_KEPT before the
    horizon's; in between it drops nothing."""
    K = fd.Y_KEPT
    s = fd.HorizonSender()
    ys = {5: 0.001 + OFF, K: 0.002 + OFF, K + 6: 0.003 + OFF, 2 * K: 0.004 + OFF}

    def exact(sync):
        return s.exact_y(sync, steps(ys[sync])) == ys[sync]

    s.frames(one(5, ys[5]))
    s.frames(one(K, ys[K]))                     # prunes: nothing is older than K - K = 0
    assert exact(5) and exact(K)
    s.frames(one(K + 6, ys[K + 6]))             # 6 SYNCs after the pruning: none
    assert exact(5) and exact(K) and exact(K + 6)
    s.frames(one(2 * K, ys[2 * K]))             # Y_KEPT after it: SYNCs before K are dropped
    assert not exact(5) and s.exact_y(5, steps(ys[5])) == grid(ys[5])
    assert exact(K) and exact(K + 6) and exact(2 * K)


# ---- HorizonReceiver: its start ---------------------------------------------------------------

def test_a_new_receiver_holds_nothing_and_counts_nothing():
    r = fd.HorizonReceiver()
    assert r.take() is None and r.gains is None
    assert (r.malformed, r.incomplete, r.unfilled) == (0, 0, 0)


def test_elements_before_any_head_are_malformed_and_a_horizon_afterwards_is_taken():
    r = fed()
    r.on_elements(hz_elements(0, [reference(100, 1)]))
    assert r.malformed == 1 and r.take() is None
    (msg, got), _ = send(fd.HorizonSender(), r, frame(100, 3, 0, 1))
    assert msg.gains == GAINS and [list(e) for e in got] == [as_wire(reference(j, 1))
                                                             for j in range(100, 103)]
    assert (r.malformed, r.incomplete, r.unfilled) == (1, 0, 0)


# ---- HorizonReceiver: heads -------------------------------------------------------------------

ORDER = "0 <= fresh <= tail <= count, count >= 1 is accepted"


@pytest.mark.parametrize("bad, why", [
    (hz_head(104, 12, 3, 9, 100)[:fd.HZ_HEAD.size - 1],
     f"HZ_HEAD frame has {fd.HZ_HEAD.size - 1} data bytes; at least {fd.HZ_HEAD.size} are needed"),
    (hz_head(104, 0, 0, 0, 100), f"HZ_HEAD count 0, fresh 0, tail 0; {ORDER}"),
    (hz_head(104, 0, 0, 0, 104), f"HZ_HEAD count 0, fresh 0, tail 0; {ORDER}"),
    (hz_head(104, 12, 5, 4, 100), f"HZ_HEAD count 12, fresh 5, tail 4; {ORDER}"),
    (hz_head(104, 12, 3, 13, 100), f"HZ_HEAD count 12, fresh 3, tail 13; {ORDER}"),
    (hz_head(104, 12, 13, 13, 100), f"HZ_HEAD count 12, fresh 13, tail 13; {ORDER}"),
    (hz_head(104, 12, 3, 12, 104), "HZ_HEAD sent whole (basis = sync = 104) with fresh 3 of "
                                   "count 12; a whole horizon sends every element"),
], ids=["short", "count 0", "count 0 whole", "fresh>tail", "tail>count", "fresh>count",
        "whole not fresh"])
def test_a_bad_head_is_malformed_says_why_and_changes_nothing(bad, why):
    """Refused, counted once, with why; the receiver keeps its basis and elements: the next
    delta on the whole horizon it holds is taken."""
    r = fed()
    s = whole_at_100(r)
    r.on_head(bad)
    assert r.malformed == 1 and r.take() is None and r.refused == why
    r.on_elements(hz_elements(0, [reference(104, 1)] * 3))       # without its head now
    assert r.malformed == 2
    (msg, got), _ = send(s, r, frame(104, 12, 3, 1))
    assert msg.sync == 104 and len(got) == 12
    assert (r.malformed, r.incomplete, r.unfilled) == (2, 0, 0)


def test_a_delta_with_no_fresh_elements_loads_what_the_drive_holds():
    """fresh 0 is allowed: HZ_HEAD alone (tail = count) loads the kept elements, its own
    SYNC's among them."""
    r = fed()
    whole_at_100(r)
    r.on_head(hz_head(104, 12, 0, 12, 100))
    msg, got = r.take()
    assert msg.sync == 104 and [list(e) for e in got] == [as_wire(reference(j, 1))
                                                          for j in range(104, 116)]
    assert (r.malformed, r.incomplete, r.unfilled) == (0, 0, 0)
    r.on_head(hz_head(108, 12, 0, 8, 100))                       # 116 … 119 follow
    assert r.take() is None
    r.on_elements(hz_elements(8, [reference(j, 2) for j in range(116, 119)]))
    r.on_elements(hz_elements(11, [reference(119, 2)]))
    msg, got = r.take()
    assert [list(e) for e in got] == [as_wire(reference(j, 1 if j < 116 else 2))
                                      for j in range(108, 120)]


def head_and_first_frame(s: fd.HorizonSender, r: fd.HorizonReceiver, n: int,
                         count: int) -> tuple[bytes, list[bytes]]:
    """The horizon of ``count`` from SYNC n, of which its head and first element frame reach
    ``r``; its head and element frames."""
    _, head, elements = s.frames(frame(n, count, 0, 1))
    r.on_head(head)
    r.on_elements(elements[0])
    return head, elements


def test_a_head_before_the_last_horizon_is_complete_counts_each_incomplete_one():
    r = fed()
    s = fd.HorizonSender()
    for n in (100, 108):
        head_and_first_frame(s, r, n, 6)                         # the second frame is lost
    assert r.incomplete == 1
    (msg, got), _ = send(s, r, frame(116, 6, 0, 1))
    assert msg.sync == 116 and len(got) == 6 and r.incomplete == 2


def test_a_complete_horizon_not_yet_taken_is_not_incomplete():
    """A head after a horizon whose frames are all in replaces it without counting it."""
    r = fed()
    s = fd.HorizonSender()
    head_and_first_frame(s, r, 100, 3)
    (msg, got), _ = send(s, r, frame(108, 3, 0, 1))
    assert msg.sync == 108 and r.incomplete == 0 and r.take() is None


def test_a_head_after_a_refused_one_counts_no_incomplete_again():
    r = fed()
    s = fd.HorizonSender()
    head, _ = head_and_first_frame(s, r, 100, 6)
    r.on_head(head[:10])                                         # the incomplete one, counted
    assert (r.incomplete, r.malformed) == (1, 1)
    (msg, got), _ = send(s, r, frame(108, 6, 0, 1))
    assert msg.sync == 108 and (r.incomplete, r.malformed) == (1, 1)


# ---- HorizonReceiver: element frames ----------------------------------------------------------

def _bad_elements():
    other = [reference(j, 5) for j in range(3)]
    too_far = fd.ELEMENT.pack(2 ** 31 - 1, 0.0, 0.0, 0.0, 0.0)   # y_d 10.7 m: beyond the stroke
    return {
        "in the gap": hz_elements(3, other),
        "across fresh": hz_elements(2, other),
        "past count": hz_elements(10, other),
        "before tail": hz_elements(8, other),
        "none": hz_elements(0, []),
        "four": fd.HZ_ELEMENTS.pack(0, 4) + b"".join(
            fd.ELEMENT.pack(0, 0.0, 0.0, 0.0, 0.0) for _ in range(4)),
        "truncated": (fd.HZ_ELEMENTS.pack(0, 3) + b"".join(
            fd.ELEMENT.pack(0, 0.0, 0.0, 0.0, 0.0) for _ in range(2))),
        "short": fd.HZ_ELEMENTS.pack(0, 1)[:3],
        "y_d beyond": fd.HZ_ELEMENTS.pack(0, 1) + too_far,
        "negative h": hz_elements(0, [[0.0, 0.0, 0.0, -1.0, 0.0]]),
    }


AMONG = "is not among the elements HZ_HEAD announced ([0, 3) and [9, 12))"
RANGE = "an HZ_ELEMENTS element is outside its range or not finite"
ELEMENTS_WHY = {"in the gap": f"HZ_ELEMENTS 3+3 {AMONG}", "across fresh": f"HZ_ELEMENTS 2+3 {AMONG}",
                "past count": f"HZ_ELEMENTS 10+3 {AMONG}", "before tail": f"HZ_ELEMENTS 8+3 {AMONG}",
                "none": f"HZ_ELEMENTS 0+0 {AMONG}", "four": f"HZ_ELEMENTS 0+4 {AMONG}",
                "truncated": "HZ_ELEMENTS frame has 44 data bytes; at least 64 are needed",
                "short": "HZ_ELEMENTS frame has 3 data bytes; at least 4 are needed",
                "y_d beyond": RANGE, "negative h": RANGE}


@pytest.mark.parametrize("name", list(_bad_elements()))
def test_a_bad_element_frame_is_malformed_and_changes_nothing(name):
    """A delta of 12 from SYNC 104: [0, 3) fresh, [9, 12) new; a frame outside those, of no or
    too many elements, shorter than it says or with an element out of range is refused, and
    the horizon is taken with its own frames, the middle from the whole horizon."""
    r = fed()
    whole_at_100(r)
    r.on_head(hz_head(104, 12, 3, 9, 100))
    r.on_elements(_bad_elements()[name])
    assert r.malformed == 1 and r.take() is None and r.refused == ELEMENTS_WHY[name]
    r.on_elements(hz_elements(0, [reference(j, 2) for j in range(104, 107)]))
    r.on_elements(hz_elements(9, [reference(j, 2) for j in range(113, 116)]))
    msg, got = r.take()
    assert [list(e) for e in got] == [as_wire(reference(j, 1 if 107 <= j < 113 else 2))
                                      for j in range(104, 116)]
    assert (r.malformed, r.incomplete, r.unfilled) == (1, 0, 0)


def test_the_padding_after_a_frames_elements_is_not_read():
    """A frame of one element: the 40 bytes after it are whatever they are (here all ones, a
    NaN if read as elements)."""
    r = fed()
    r.on_head(hz_head(100, 1, 1, 1, 100))
    data = fd.HZ_ELEMENTS.pack(0, 1) + fd.ELEMENT.pack(200, 0.5, 1.0, 2.0, 3.0) + b"\xff" * 40
    r.on_elements(data)
    msg, got = r.take()
    assert [list(e) for e in got] == [[200 * fd.Y_STEP_M, 0.5, 1.0, 2.0, 3.0]]
    assert r.malformed == 0


def test_delta_elements_far_beyond_the_basis_sync_are_taken():
    """The new far elements of a delta at large SYNCs (their offsets far below the SYNC of the
    whole horizon) are taken by their offset from the head's SYNC."""
    s, r = fd.HorizonSender(), fd.HorizonReceiver()
    send(s, r, frame(5000, 250, 0, 1))
    (msg, got), k = send(s, r, frame(5008, 250, NEAR, 1, theta=0.5))
    assert k == 1 + per(NEAR) + per(8) and len(got) == 250 and r.unfilled == 0
    assert list(got[-1]) == as_wire([reference(5257, 1)[0], 0.1 + 1, reference(5257, 1)[2] + 0.5,
                                     0.3 + 1, 2.0 + 1])


# ---- HorizonReceiver: gains -------------------------------------------------------------------

def test_bad_gains_frames_are_malformed_each_and_change_nothing():
    """A short frame, a part other than 0 and 1: each counted, the gains held stay."""
    r = fed()
    whole_at_100(r)
    other = dataclasses.replace(GAINS, k1_per_s=123.0)
    a, b = fd.gains_frames(other)
    r.on_gains(a[:fd.HZ_GAINS.size - 1])
    assert r.refused == f"HZ_GAINS frame has {fd.HZ_GAINS.size - 1} data bytes; at least 64 are needed"
    r.on_gains(b"\x02" + a[1:])
    assert r.refused == "HZ_GAINS part 2; 0 or 1 is accepted"
    r.on_gains(b"\x01" + a[1:2])
    assert r.malformed == 3
    taken, _ = send(fd.HorizonSender(), r, frame(108, 3, 0, 1), drop={0, 1})
    assert taken[0].gains == GAINS and r.malformed == 3


def test_a_gains_update_without_its_second_part_is_not_used_until_it_comes():
    other = dataclasses.replace(GAINS, k1_per_s=123.0)
    a, b = fd.gains_frames(other)
    r = fed()
    whole_at_100(r)
    s = fd.HorizonSender()
    r.on_gains(a)
    taken, _ = send(s, r, frame(108, 3, 0, 1), drop={0, 1})
    assert taken[0].gains == GAINS
    r.on_gains(b)
    taken, _ = send(s, r, frame(116, 3, 0, 1), drop={0, 1})
    assert taken[0].gains == other and r.gains == other and r.malformed == 0


def test_a_horizon_without_any_gains_is_incomplete_each_time():
    """Without gains the drive cannot take a horizon: counted incomplete, and dropped (its
    late frames are then without a head)."""
    r = fd.HorizonReceiver()
    s = fd.HorizonSender()
    for n in (100, 108):
        taken, _ = send(s, r, frame(n, 3, 0, 1), drop={0, 1})
        assert taken is None
    assert (r.incomplete, r.malformed) == (2, 0)
    r.on_elements(hz_elements(0, [reference(108, 1)] * 3))
    assert r.malformed == 1
    (msg, got), _ = send(fd.HorizonSender(), r, frame(116, 3, 0, 1))
    assert msg.gains == GAINS and (r.incomplete, r.malformed) == (2, 1)


def test_gains_out_of_range_are_malformed_and_the_gains_held_stay():
    """k₁ = 0 (k₁ > 0 is required): each update counted, the horizon taken with the gains
    held."""
    r = fed()
    whole_at_100(r)
    bad = fd.gains_frames(dataclasses.replace(GAINS, k1_per_s=0.0))
    s = fd.HorizonSender()
    for n in (108, 116):
        for data in bad:
            r.on_gains(data)
        taken, _ = send(s, r, frame(n, 3, 0, 1), drop={0, 1})
        assert taken[0].gains == GAINS and r.gains == GAINS
    assert r.malformed == 2 and r.refused == "k1_per_s = 0.0 is outside (0.0, 1000000000000.0]"


def test_gains_whose_stroke_is_empty_make_each_horizon_malformed():
    """stroke_min_m must lie below stroke_max_m (DriveHorizon's own check): every horizon on
    such gains is refused and counted, its late frames without a head; good gains end it."""
    flat = dataclasses.replace(GAINS, stroke_min_m=0.1, stroke_max_m=0.1)
    r = fed(flat)
    s = fd.HorizonSender()
    for n in (100, 108):
        taken, _ = send(s, r, frame(n, 3, 0, 1), drop={0, 1})
        assert taken is None
    assert r.malformed == 2 and r.incomplete == 0
    assert r.refused == "DriveHorizon gains: stroke_min_m 0.1 must be below stroke_max_m 0.1"
    r.on_elements(hz_elements(0, [reference(108, 1)] * 3))
    assert r.malformed == 3
    (msg, got), _ = send(fd.HorizonSender(), r, frame(116, 3, 0, 1))
    assert msg.gains == GAINS and r.malformed == 3


# ---- answer_frames ----------------------------------------------------------------------------

def test_an_answer_without_samples_is_its_head_alone_first_sync_0():
    fb = feedback(0, sync=500)
    [head] = fd.answer_frames(fb)
    assert head == fd._pad(fd.FB_HEAD.pack(7, 0x0627, -3, 500, 200, 0, 0, 0, 0, fd.LAYOUT))
    assert answered(fd.AnswerReceiver(), [head]) == fb


def test_samples_up_to_0xffff_syncs_after_the_first_go_and_later_ones_wait():
    fb = feedback(3, first=1000, step=0xFFFF)             # 1000, 1000 + 0xFFFF, 1000 + 0x1FFFE
    frames = fd.answer_frames(dataclasses.replace(fb, samples=fb.samples[:2] + (
        dataclasses.replace(fb.samples[2], sync=1000 + 0x10000),)))
    assert fd.FB_HEAD.unpack_from(frames[0])[7:] == (2, 1000, fd.LAYOUT)
    got = answered(fd.AnswerReceiver(), frames)
    assert got.samples == fb.samples[:2]


def test_an_answer_that_cannot_go_on_the_bus_names_the_frames():
    fb = feedback(1, statusword=0x10000)
    with pytest.raises(EncodeError, match=r"^DriveHorizonFeedback cannot go in FB frames: "):
        fd.answer_frames(fb)


# ---- AnswerReceiver ---------------------------------------------------------------------------

def test_an_answer_of_backfill_max_samples_is_taken_and_one_more_is_malformed():
    r = fd.AnswerReceiver()
    assert (r.malformed, r.incomplete) == (0, 0)
    fb = feedback(BACKFILL_MAX)
    frames = fd.answer_frames(fb)
    assert len(frames) == 1 + BACKFILL_MAX // fd.SAMPLES_PER_FRAME
    assert answered(r, frames) == fb and r.malformed == 0
    over = fd.answer_frames(feedback(BACKFILL_MAX + 1))
    for _ in range(2):
        assert r.on_head(over[0]) is None
    assert r.malformed == 2
    assert r.refused == f"FB_HEAD announces {BACKFILL_MAX + 1} samples; at most {BACKFILL_MAX} are accepted"
    assert r.on_samples(over[1]) is None and r.malformed == 3      # without its head
    assert answered(r, frames) == fb and (r.malformed, r.incomplete) == (3, 0)


def test_a_head_before_the_last_answer_is_complete_counts_each_incomplete_one():
    r = fd.AnswerReceiver()
    fb = feedback(5)
    head, first4, last = fd.answer_frames(fb)
    for _ in range(2):
        assert r.on_head(head) is None and r.on_samples(first4) is None
    assert r.incomplete == 1
    assert r.on_head(head) is None and r.incomplete == 2
    assert r.on_samples(last) is None and r.on_samples(first4) == fb
    assert (r.malformed, r.incomplete) == (0, 2)


def test_a_refused_head_drops_the_answer_and_its_late_samples():
    """The incomplete answer is counted once; its last frame, after a refused head, has no
    head; the next head is not counted again."""
    r = fd.AnswerReceiver()
    fb = feedback(5)
    head, first4, last = fd.answer_frames(fb)
    r.on_head(head)
    r.on_samples(first4)
    assert r.on_head(head[:fd.FB_HEAD.size - 1]) is None
    assert r.refused == (f"FB_HEAD (layout 3) frame has {fd.FB_HEAD.size - 1} data bytes; "
                         f"at least {fd.FB_HEAD.size} are needed")
    assert (r.malformed, r.incomplete) == (1, 1)
    assert r.on_samples(last) is None and r.malformed == 2
    assert answered(r, [head, first4, last]) == fb and (r.malformed, r.incomplete) == (2, 1)


def test_faults_with_unknown_bits_make_the_answer_malformed():
    r = fd.AnswerReceiver()
    head = fd._pad(fd.FB_HEAD.pack(7, 0x0627, -3, 500, 200, 0, 1 << 31, 0, 0, fd.LAYOUT))
    assert r.on_head(head) is None and r.malformed == 1
    assert r.refused == "faults = 2147483648 has bits outside the defined Fault mask 0x1FFF"
    fb = feedback(0, faults=Fault.COMMAND_HORIZON_EXHAUSTED)
    assert answered(r, fd.answer_frames(fb)) == fb and r.malformed == 1


def _bad_samples():
    ok = (0, 0, 0, 0, 1)
    return {
        "none": fb_samples(0, []),
        "five": fd.FB_SAMPLES.pack(0, 5) + fd.SAMPLE.pack(*ok) * 5,
        "past the count": fb_samples(5, [ok]),
        "running past": fb_samples(3, [ok] * 4),
        "truncated": fd.FB_SAMPLES.pack(0, 2) + fd.SAMPLE.pack(*ok),
        "short": b"\0",
        "u beyond 100 V": fb_samples(0, [(0, 0, 0, 100_000_001, 1)]),
        "y_d beyond 10 m": fb_samples(0, [(0, 0, 2 ** 31 - 1, 0, 1)]),
        "unknown flag": fb_samples(0, [(0, 0, 0, 0, 0x80)]),
    }


NOT_AMONG = "is not among the 5 samples FB_HEAD announced"
SAMPLES_WHY = {"none": f"FB_SAMPLES 0+0 {NOT_AMONG}", "five": f"FB_SAMPLES 0+5 {NOT_AMONG}",
               "past the count": f"FB_SAMPLES 5+1 {NOT_AMONG}",
               "running past": f"FB_SAMPLES 3+4 {NOT_AMONG}",
               "truncated": "FB_SAMPLES frame has 17 data bytes; at least 32 are needed",
               "short": "FB_SAMPLES frame has 1 data bytes; at least 2 are needed",
               "u beyond 100 V": "u_v (×1e-6) = 100000001 is outside [-100000000, 100000000]",
               "y_d beyond 10 m": "y_d_m = 10.737418235 is outside [-10.0, 10.0]",
               "unknown flag": "flags = 128 has bits outside the defined DriveSampleFlags mask 0x7"}


@pytest.mark.parametrize("name", list(_bad_samples()))
def test_a_bad_samples_frame_is_malformed_and_changes_nothing(name):
    """An answer of 5 samples ([0, 4) and [4, 5)): a frame of no or too many samples, beyond
    those announced, shorter than it says or with a value out of range is refused, once, and
    the answer is taken with its own frames."""
    r = fd.AnswerReceiver()
    fb = feedback(5)
    head, first4, last = fd.answer_frames(fb)
    r.on_head(head)
    assert r.on_samples(_bad_samples()[name]) is None and r.malformed == 1
    assert r.refused == SAMPLES_WHY[name]
    assert r.on_samples(first4) is None and r.on_samples(last) == fb
    assert (r.malformed, r.incomplete) == (1, 0)


@pytest.mark.parametrize("order", ["first twice", "last twice"])
def test_a_samples_frame_sent_twice_is_malformed_the_second_time(order):
    r = fd.AnswerReceiver()
    fb = feedback(5)
    head, first4, last = fd.answer_frames(fb)
    r.on_head(head)
    twice, other = (first4, last) if order == "first twice" else (last, first4)
    assert r.on_samples(twice) is None and r.on_samples(twice) is None
    assert r.malformed == 1
    assert r.on_samples(twice) is None and r.malformed == 2
    assert r.on_samples(other) == fb and r.malformed == 2


@pytest.mark.parametrize("twice", [0, 1])
def test_an_element_frame_received_twice_is_malformed_and_does_not_stand_in_for_a_lost_one(twice):
    """A delta of 6 fresh elements in frames [0, 3) and [3, 6): one frame comes twice, the
    other is lost. The repeat is refused, so the horizon is not taken with older elements in
    the lost frame's place; the lost frame, coming late, completes it."""
    r = fed()
    s = whole_at_100(r, count=fd.ELEMENTS_PER_FRAME * 20)
    gains, head, elements = s.frames(frame(103, 6, 6, 1, theta=0.5))
    assert gains == [] and len(elements) == 2
    r.on_head(head)
    r.on_elements(elements[twice])
    r.on_elements(elements[twice])
    assert r.take() is None and r.malformed == 1
    assert r.refused == f"HZ_ELEMENTS {3 * twice}+3 came before for this HZ_HEAD (a frame received twice)"
    r.on_elements(elements[1 - twice])
    msg, taken = r.take()
    assert [e.u_a_v for e in taken[:6]] == [as_wire([*reference(j, 1)[:2], reference(j, 1)[2] + 0.5,
                                                    *reference(j, 1)[3:]])[2] for j in range(103, 109)]
    assert r.malformed == 1


@pytest.mark.parametrize("layout", [0, 1, 2, 4])
def test_a_head_of_another_frame_layout_is_refused_with_why(layout):
    """A peer of another protocol version: 0 is the zero padding where the f64 layout's heads
    ended, 1 and 2 earlier layouts' numbers, 4 a later one. Neither a horizon nor an answer is taken, and
    the next head of this layout is."""
    r = fed()
    s = fd.HorizonSender()
    gains, head, elements = s.frames(frame(100, 4, 0, 1))
    other = bytearray(head)
    other[fd.HZ_HEAD.size - 1] = layout
    r.on_head(bytes(other))
    for data in elements:
        r.on_elements(data)
    assert r.take() is None and r.malformed == 1 + len(elements)
    assert r.refused.startswith("HZ_ELEMENTS without its HZ_HEAD")
    r.on_head(bytes(other))
    assert r.refused == (f"HZ_HEAD of frame layout {layout}; this drive reads layout 3 only: "
                         "the peer runs another arcdrive protocol version")
    r.on_head(head)
    for data in elements:
        r.on_elements(data)
    assert len(r.take()[1]) == 4
    a = fd.AnswerReceiver()
    fb_head, *rows = fd.answer_frames(feedback(3))
    wrong = bytearray(fb_head)
    wrong[fd.FB_HEAD.size - 1] = layout
    assert a.on_head(bytes(wrong)) is None and a.malformed == 1
    assert a.refused.startswith(f"FB_HEAD of frame layout {layout}; this master reads layout 3")
    assert answered(a, [fb_head, *rows]) == feedback(3)


def test_an_answer_head_of_layout_2_is_too_short_and_says_which_layout_is_read():
    """Layout 2's FB_HEAD had no start: 31 bytes, sent as 32. A master of layout 3 refuses it
    by its length, naming the layout it reads, and takes the next answer of its own."""
    old = fd._pad(struct.pack("<HHiQHIBQB", 7, 0x0627, -3, 500, 200, 0, 0, 0, 2))
    assert len(old) == 32 < fd.FB_HEAD.size
    a = fd.AnswerReceiver()
    assert a.on_head(old) is None and a.malformed == 1
    assert a.refused == ("FB_HEAD (layout 3) frame has 32 data bytes; at least "
                         f"{fd.FB_HEAD.size} are needed")
    assert answered(a, fd.answer_frames(feedback(2))) == feedback(2)


def test_a_horizon_sent_whole_is_whole_frames_frames():
    """The figure a SocketCAN transmit queue is held against (the daemon's CAN link): a new
    sender's first horizon of HORIZON_MIN elements goes whole, gains and head included."""
    from arcdrive.protocol.can.horizon import HORIZON_MIN
    gains, head, elements = fd.HorizonSender().frames(frame(100, HORIZON_MIN, 0, 1))
    assert len(gains) + 1 + len(elements) == fd.WHOLE_FRAMES == 87
