"""The split exchange on CAN FD (protocol.can.fd): the drive loads what the master meant, a
lost frame never makes it load another reference's elements, the answer comes back exactly,
bad frames change nothing, and the DBC reads the same values as the code."""
import math
import struct

import cantools
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arcdrive.protocol.can import fd
from arcdrive.protocol.can.files import dbc_path
from arcdrive.protocol.can.horizon import HorizonFrame
from arcdrive.protocol.enums import DriveSampleFlags, Fault
from arcdrive.protocol.errors import EncodeError
from arcdrive.protocol.messages.horizon import (
    DriveHorizon, DriveHorizonFeedback, DriveSample, HorizonGains)

GAINS = HorizonGains(400.0, 20.0, 30.0, 10.0, 0.02, 2e5, 40.0, 10.0, 4e-4, -0.19, 0.19, 2.0, 20.0)
H, EVERY, NEAR = 250, 8, 16
DB = cantools.database.load_file(str(dbc_path()))


def f32(x: float) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


def reference(j: int, ref: int) -> list[float]:
    """Element j of reference ``ref``; a different ref differs in every field."""
    return [1e-4 * (j % 1000) + 0.01 * ref, 0.1 + ref, -0.5 + 1e-3 * (j % 1000) + ref, 0.3 + ref,
            2.0 + ref]


def frame(n: int, count: int, keep: int, ref: int, theta: float = 0.0) -> HorizonFrame:
    flat = []
    for j in range(n, n + count):
        e = reference(j, ref)
        e[2] += theta                    # the newest θ̂ moves u_a only
        flat += e
    head = DriveHorizon(seq=n & 0xFFFF, controlword=15, sync=n, ack=max(n - 8, 0), start=ref,
                        gains=GAINS, elements=())
    return HorizonFrame(head, flat, keep)


def send(sender, receiver, fr, drop=()):
    """Every frame of ``fr`` to ``receiver`` except those whose index is in ``drop``."""
    gains, head, elements = sender.frames(fr)
    frames = [(receiver.on_gains, d) for d in gains] + [(receiver.on_head, head)] + \
        [(receiver.on_elements, d) for d in elements]
    for i, (handler, data) in enumerate(frames):
        if i not in drop:
            handler(data)
    return receiver.take(), len(frames)


def as_wire(e) -> list[float]:
    """What the drive holds of an element: y_d in whole steps of 5 nm, the rest rounded to f32."""
    return [round(e[0] / 5e-9) * fd.Y_STEP_M] + [f32(x) for x in e[1:]]


def per(n: int) -> int:
    """Element frames of a run of n elements: three to a frame (HZ_ELEMENTS)."""
    return -(-n // 3)


def test_a_whole_horizon_then_deltas_load_what_the_master_meant():
    s, r = fd.HorizonSender(), fd.HorizonReceiver()
    (msg, elements), k = send(s, r, frame(100, H, 0, 1))
    assert (msg.sync, msg.seq, msg.ack, msg.start, msg.gains) == (100, 100, 92, 1, GAINS)
    assert len(elements) == H and k == 2 + 1 + per(H)          # gains, head, 84 frames
    assert [list(e) for e in elements] == [as_wire(reference(j, 1)) for j in range(100, 350)]
    # a short horizon: its 16 elements, nothing else
    (msg, elements), k = send(s, r, frame(108, NEAR, NEAR, 1, theta=0.25))
    assert len(elements) == NEAR and k == 1 + per(NEAR)
    assert elements[0].u_a_v == f32(reference(108, 1)[2] + 0.25)
    # a full one as a delta: 16 fresh, 16 new far ones (350 … 365), the middle from before
    (msg, elements), k = send(s, r, frame(116, H, NEAR, 1, theta=0.5))
    assert len(elements) == H and k == 1 + per(NEAR) + per(16)
    for i, e in enumerate(elements):
        j = 116 + i
        fresh = i < NEAR or j >= 350
        theta = 0.5 if fresh else (0.25 if j < 124 else 0.0)
        want = reference(j, 1)
        want[2] += theta
        assert list(e) == as_wire(want), (j, theta)
    assert s.whole == 1


def test_a_new_reference_goes_whole_and_a_pause_does_not():
    s, r = fd.HorizonSender(), fd.HorizonReceiver()
    send(s, r, frame(100, H, 0, 1))
    _, k = send(s, r, frame(140, H, NEAR, 1))            # 40 SYNCs later: still a delta
    assert k == 1 + per(NEAR) + per(40) and s.whole == 1
    (msg, elements), k = send(s, r, frame(148, H, 0, 2))  # a new reference: whole
    assert s.whole == 2 and k == 2 + 1 + per(H)
    assert [list(e) for e in elements] == [as_wire(reference(j, 2)) for j in range(148, 398)]


def test_a_drive_that_missed_the_whole_horizon_takes_nothing_until_the_next():
    s, r = fd.HorizonSender(), fd.HorizonReceiver()
    send(s, r, frame(100, H, 0, 1))
    taken, _ = send(s, r, frame(108, H, 0, 2), drop={2})  # the new reference's head is lost
    assert taken is None
    for n in (116, 124):     # deltas on the new reference: the drive holds ref 1's elements
        taken, _ = send(s, r, frame(n, H, NEAR, 2))
        assert taken is None
    assert r.unfilled == 2
    s.answered(124, held=100)                # its answer: it holds far fewer than it was sent
    (msg, elements), k = send(s, r, frame(132, H, NEAR, 2))
    assert k == 2 + 1 + per(H) and s.whole == 3
    assert [list(e) for e in elements] == [as_wire(reference(j, 2)) for j in range(132, 382)]


def test_a_lost_element_frame_drops_that_horizon_and_the_next_loads_up_to_the_hole():
    s, r = fd.HorizonSender(), fd.HorizonReceiver()
    send(s, r, frame(100, H, 0, 1))
    # the delta's last frame (SYNC 365: 350 … 365 in threes) is lost: that horizon is not
    # loaded at all
    taken, k = send(s, r, frame(116, H, NEAR, 1), drop={per(NEAR) + per(16)})
    assert taken is None
    taken, _ = send(s, r, frame(124, NEAR, NEAR, 1))
    assert r.incomplete == 1 and len(taken[1]) == NEAR
    # the next delta sends 366 … 381 only: the drive loads up to SYNC 364, its elements kept
    (msg, elements), _ = send(s, r, frame(132, H, NEAR, 1))
    assert len(elements) == 365 - 132 and r.unfilled == 1
    s.answered(132, held=364 - 132)          # 17 short of what it was sent: within the slack
    assert not s.whole_next
    send(s, r, frame(140, NEAR, NEAR, 1))
    (msg, elements), _ = send(s, r, frame(148, H, NEAR, 1))
    assert len(elements) == 365 - 148 and r.unfilled == 2 and s.whole == 1
    s.answered(148, held=364 - 148)          # 33 short: the next horizon goes whole
    assert s.whole_next
    (msg, elements), _ = send(s, r, frame(156, H, NEAR, 1))
    assert len(elements) == H and s.whole == 2


def test_a_steady_answer_asks_for_no_whole_horizon():
    s = fd.HorizonSender()
    s.frames(frame(100, H, 0, 1))
    s.answered(100, held=H - 1)
    s.answered(100, held=H - 1 - fd.HELD_SLACK)
    assert not s.whole_next
    s.answered(100, held=H - 2 - fd.HELD_SLACK)
    assert s.whole_next


def test_an_answer_read_late_is_held_against_what_the_drive_had_been_sent():
    # the master reads the answer of SYNC 100 only after five more horizons went out (a busy
    # loop, a backlog on the bus): the drive held all that it had been sent by SYNC 100, so no
    # whole horizon follows; an answer that is short of that by more than the slack asks for one
    s = fd.HorizonSender()
    for n in range(100, 148, 8):
        s.frames(frame(n, H, 0 if n == 100 else NEAR, 1))
    s.answered(100, held=H - 1)
    assert not s.whole_next
    s.answered(108, held=H - 1)
    s.answered(116, held=H - 2 - fd.HELD_SLACK)
    assert s.whole_next


samples = st.integers(0, 2 ** 40).flatmap(lambda first: st.lists(st.builds(
    lambda d, pos, y, u, fl: (d, pos, y, u, fl), st.integers(0, 3), st.integers(-10**7, 10**7),
    st.integers(-2 * 10**9, 2 * 10**9).map(lambda k: k * fd.Y_STEP_M), st.integers(-10**8, 10**8),
    st.sampled_from([f for f in DriveSampleFlags])), max_size=64).map(
        lambda rows: (first, rows)))


@settings(max_examples=300, deadline=None)
@given(samples, st.integers(0, 0xFFFF), st.integers(0, 0xFFFF), st.integers(0, 2 ** 64 - 1),
       st.sampled_from([Fault.NONE, Fault.COMMAND_HORIZON_EXHAUSTED]))
def test_the_answer_comes_back_exactly(taken, seq, held, start, faults):
    first, rows = taken
    sync, out = first, []
    for d, pos, y, u, fl in rows:
        sync += d + (1 if out else 0)
        out.append(DriveSample(sync, pos, y, u / 1e6, fl))
    fb = DriveHorizonFeedback(seq=seq, statusword=0x0627, position_counts=-42, sync=sync + 5,
                              held=held, start=start, faults=faults, samples=tuple(out))
    if out and out[-1].sync - out[0].sync > 0xFFFF:
        return
    frames = fd.answer_frames(fb)
    assert all(len(f) in fd.FD_LENGTHS for f in frames)
    r = fd.AnswerReceiver()
    got = r.on_head(frames[0])
    for data in frames[1:]:
        assert got is None
        got = r.on_samples(data)
    assert got == fb and r.malformed == 0


def test_bad_frames_are_counted_and_change_nothing():
    s, r = fd.HorizonSender(), fd.HorizonReceiver()
    gains, head, elements = s.frames(frame(100, 4, 0, 1))
    for data in gains:
        r.on_gains(data)
    r.on_head(head[:20])                                   # short
    r.on_elements(elements[0])                              # no head taken
    bad = bytearray(elements[1])
    bad[8:12] = struct.pack("<f", math.nan)
    r.on_head(head)
    r.on_elements(bytes(bad))                               # a NaN ẏ_d
    assert r.take() is None and r.malformed == 3
    r.on_elements(elements[0])
    r.on_elements(elements[1])
    msg, taken = r.take()
    assert len(taken) == 4
    bad_head = bytearray(head)
    struct.pack_into("<HHH", bad_head, 28, 4, 5, 2)         # fresh > tail
    r.on_head(bytes(bad_head))
    assert r.malformed == 4 and r.take() is None
    a = fd.AnswerReceiver()
    fb = DriveHorizonFeedback(seq=1, statusword=0x0627, position_counts=0, sync=9, held=3,
                              start=0, samples=(DriveSample(8, 1, 0.0, 0.5),))
    head_fb, samples_fb = fd.answer_frames(fb)
    assert a.on_samples(samples_fb) is None                 # no head yet
    not_cia402 = bytearray(head_fb)
    struct.pack_into("<H", not_cia402, 2, 0xFFFF)
    assert a.on_head(bytes(not_cia402)) is None and a.on_samples(samples_fb) is None
    assert a.malformed == 2
    assert a.on_head(head_fb) is None and a.on_samples(samples_fb) == fb


@pytest.mark.parametrize("y_d", [math.nan, math.inf, 11.0])
def test_an_answer_that_cannot_go_on_the_bus_is_an_encode_error(y_d):
    fb = DriveHorizonFeedback(seq=1, statusword=0x0627, position_counts=0, sync=9, held=3,
                              start=0, samples=(DriveSample(8, 1, y_d, 0.5),))
    with pytest.raises(EncodeError, match="FB frames"):
        fd.answer_frames(fb)


def test_an_element_out_of_range_is_refused_before_the_bus():
    s = fd.HorizonSender()
    fr = frame(100, 4, 0, 1)
    flat = list(fr.flat)
    flat[2] = 1e3                                           # |u_a| beyond 100 V
    with pytest.raises(EncodeError, match="u_a_v"):
        s.frames(fr._replace(flat=flat))


def test_the_dbc_reads_every_split_frame_as_the_code_wrote_it():
    s = fd.HorizonSender()
    fr = frame(1 << 33, 3, 0, 7, theta=0.125)
    gains, head, elements = s.frames(fr)
    msg = DB.get_message_by_frame_id(fd.Ids(1).hz_head)
    assert msg.is_fd and msg.length == len(head)
    assert msg.decode(head) == {"Seq": (1 << 33) & 0xFFFF, "Controlword": 15, "Sync": 1 << 33,
                                "Ack": (1 << 33) - 8, "Start": 7, "Count": 3, "Fresh": 3,
                                "Tail": 3, "Basis": 1 << 33, "Layout": fd.LAYOUT}
    [only] = elements
    el = DB.get_message_by_frame_id(fd.Ids(1).hz_elements).decode(only)
    assert (el["Offset"], el["Count"]) == (0, 3)
    for i in range(3):
        want = as_wire(reference((1 << 33) + i, 7))
        want[2] = f32(reference((1 << 33) + i, 7)[2] + 0.125)
        assert [el[f"E{i}_{k}"] for k in ("YDesired", "VDesired", "Ua", "H", "G")] == want
    g = DB.get_message_by_frame_id(fd.Ids(1).hz_gains)
    both = {**g.decode(gains[0]), **g.decode(gains[1])}
    assert [both[k] for k in ("K1", "KP1", "KP2", "Epsilon", "P0", "C", "KsMax", "ULimit",
                              "Period", "StrokeMin", "StrokeMax", "StopDecel", "AMax")] \
        == [float(x) for x in (GAINS.k1_per_s, GAINS.k_p1, GAINS.k_p2, GAINS.epsilon,
                               GAINS.p0_m_s, GAINS.c, GAINS.ks_max, GAINS.u_limit_v,
                               GAINS.period_s, GAINS.stroke_min_m, GAINS.stroke_max_m,
                               GAINS.stop_decel_m_s2, GAINS.a_max_m_s2)]
    fb = DriveHorizonFeedback(seq=3, statusword=0x0627, position_counts=-1234, sync=500,
                              held=240, start=480, faults=Fault.COMMAND_HORIZON_EXHAUSTED,
                              samples=tuple(DriveSample(490 + i, 10 * i, 1e-3 * i, 0.25 * i,
                                                        DriveSampleFlags.ENABLED)
                                            for i in range(5)))
    head_fb, *samples_fb = fd.answer_frames(fb)
    h = DB.get_message_by_frame_id(fd.Ids(1).fb_head).decode(head_fb, scaling=False)
    assert h == {"Seq": 3, "Statusword": 0x0627, "PositionActual": -1234, "Sync": 500,
                 "Held": 240, "Start": 480, "Faults": int(Fault.COMMAND_HORIZON_EXHAUSTED),
                 "Count": 5,
                 "FirstSync": 490, "Layout": fd.LAYOUT}
    rows = DB.get_message_by_frame_id(fd.Ids(1).fb_samples)
    second = rows.decode(samples_fb[1], scaling=False)
    assert (second["Index"], second["Count"]) == (4, 1)
    assert (second["S0_SyncOffset"], second["S0_Position"], second["S0_YDesired"],
            second["S0_Voltage"], second["S0_Flags"]) == (4, 40, 800_000, 1_000_000,
                                                          int(DriveSampleFlags.ENABLED))
    assert rows.decode(samples_fb[1])["S0_YDesired"] == 4e-3


def test_the_eds_names_the_split_profile_cob_ids():
    import canopen
    from arcdrive.protocol.can.files import eds_path
    od = canopen.import_od(str(eds_path()), node_id=3)
    ids = fd.Ids(3)
    assert [od[i][1].default for i in (0x1401, 0x1402, 0x1403, 0x1801, 0x1802)] == [
        ids.hz_head, ids.hz_elements, ids.hz_gains, ids.fb_head, ids.fb_samples]
    for name, can_id in (("HZ_HEAD", ids.hz_head), ("FB_SAMPLES", ids.fb_samples)):
        assert DB.get_message_by_name(f"{name}_Node1").frame_id == can_id - 3 + 1


def test_an_answer_gives_back_each_y_d_exactly_as_the_master_sent_it():
    """y_d crosses the bus in 5 nm steps, and the master tells by equality which element the
    drive ran; the sender's record turns each step back into the y_d it sent for that SYNC,
    of either reference when a SYNC had two, and leaves a y_d it never sent on the grid."""
    def y(j, ref):                                        # 1.3 nm off the grid
        return reference(j, ref)[0] + 1.3e-9

    def off_grid(fr):
        flat = list(fr.flat)
        for i in range(0, len(flat), 5):
            flat[i] += 1.3e-9
        return fr._replace(flat=flat)

    def grid(x):
        return round(x / 5e-9) * fd.Y_STEP_M

    s = fd.HorizonSender()
    s.frames(off_grid(frame(100, H, 0, 1)))
    s.frames(off_grid(frame(108, H, 0, 2)))               # a new reference from SYNC 108
    sent = [y(j, 1 if j < 110 else 2) for j in range(104, 114)]
    sent += [0.0123456789, y(115, 1)]     # the drive's own stop (not sent); the old reference's
    fb = DriveHorizonFeedback(seq=1, statusword=0x0627, position_counts=0, sync=116, held=200,
                              start=0, samples=tuple(DriveSample(104 + i, 0, grid(v), 0.0)
                                            for i, v in enumerate(sent)))
    head, *rows = fd.answer_frames(fb)

    def answer(receiver):
        got = receiver.on_head(head)
        for data in rows:
            got = receiver.on_samples(data)
        return [x.y_d_m for x in got.samples]

    assert answer(fd.AnswerReceiver(s.exact_y)) == sent[:10] + [grid(sent[10]), sent[11]]
    assert answer(fd.AnswerReceiver()) == [grid(v) for v in sent]
    assert all(grid(v) != v for v in sent)
    # a third reference from SYNC 112 whose y_d at 112 lies in the same step as the second's:
    # the drive holds the newest, so that is what the step is read as
    fr = frame(112, H, 0, 3)
    flat = list(fr.flat)
    flat[0] = y(112, 2) + 1e-10
    s.frames(fr._replace(flat=flat))
    assert grid(flat[0]) == grid(y(112, 2))
    again = DriveHorizonFeedback(seq=2, statusword=0x0627, position_counts=0, sync=116,
                                 held=200, start=0, samples=(DriveSample(112, 0, grid(flat[0]), 0.0),))
    r = fd.AnswerReceiver(s.exact_y)
    head, *rows = fd.answer_frames(again)
    r.on_head(head)
    assert r.on_samples(rows[0]).samples[0].y_d_m == flat[0]


def test_the_eds_revision_names_this_frame_layout():
    """A master reads 0x1018 sub3 by SDO to tell which layout the drive speaks: its major
    revision changes with every change of the split frames that an older peer cannot read."""
    import canopen
    from arcdrive.protocol.can.files import eds_path
    od = canopen.import_od(str(eds_path()), node_id=1)
    assert od[0x1018][3].default >> 16 == fd.LAYOUT == 3
    assert od.device_information.revision_number >> 16 == fd.LAYOUT
