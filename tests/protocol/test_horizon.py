"""The drive's half of DCARC (protocol.can.horizon) and the sample backfill
(protocol.can.backfill): horizon exhaustion, late and overtaken commands, every sample once and
in order, and the lockstep equivalence with the master's own law."""
from __future__ import annotations

import random

import pytest

from arcdrive.protocol.can.backfill import Reassembly, SampleRing
from arcdrive.protocol.can.horizon import (
    HORIZON_MIN, SETTLE_SAMPLES, LawStep, Element, FeedbackParams, HorizonLaw, saturate)

T = 0.4e-3


class _Mass:
    """x'' = u / M, exact under zero-order hold: the plant a stop is judged on."""

    def __init__(self, x0_m: float = 0.0, v0_mps: float = 0.0, m: float = 0.06) -> None:
        self.x, self.v, self.m = x0_m, v0_mps, m

    def step(self, u_v: float) -> float:
        a = u_v / self.m
        self.x += self.v * T + 0.5 * a * T * T
        self.v += a * T
        return self.x


def _ramp(first: int, count: int, y0_m: float, v_mps: float) -> list[Element]:
    return [Element(y0_m + v_mps * (first + i) * T, v_mps, 0.0, 0.5) for i in range(count)]


def test_exhausted_horizon_stops_the_axis_inside_the_stroke_then_faults():
    v = 0.1
    law = HorizonLaw(FeedbackParams())
    plant = _Mass(0.0, v)
    law.load(0, _ramp(0, HORIZON_MIN, 0.0, v))
    y, samples = 0.0, []
    for n in range(HORIZON_MIN + 200):
        s = law.step(n, y)
        samples.append(s)
        y = plant.step(s.u_v)
    stop_at = next(s.sync for s in samples if s.stopping)
    assert stop_at == HORIZON_MIN                      # the first SYNC without an element
    # y_d decelerates at stop_decel (5 m/s²) from (y_d, v) of the last element: 20 ms, and
    # comes to rest v²/(2a) = 1 mm beyond it (hand calculation)
    y_last = (HORIZON_MIN - 1) * T * v
    rest = [s for s in samples if s.stopping and s.y_d_m == samples[-1].y_d_m]
    assert samples[-1].y_d_m == pytest.approx(y_last + v * v / (2 * 5.0), abs=1e-12)
    assert rest[0].sync == pytest.approx(HORIZON_MIN + 0.1 / 5.0 / T, abs=1)
    assert abs(plant.v) < 1e-3 and abs(plant.x - samples[-1].y_d_m) < 50e-6
    # held at rest for SETTLE_SAMPLES, then the fault: u = 0 from then on
    assert law.exhausted
    faulted = [s for s in samples if s.u_v == 0.0 and s.sync > rest[0].sync]
    assert faulted[0].sync == rest[0].sync + SETTLE_SAMPLES      # 50 samples held at rest
    assert all(s.u_v == 0.0 for s in samples if s.sync >= faulted[0].sync)
    # a command during the stop is refused; the master's reset takes the drive back
    assert not law.load(HORIZON_MIN + 10, _ramp(0, HORIZON_MIN, 0.0, 0.0))
    law.reset()
    assert not law.exhausted and law.load(400, _ramp(0, HORIZON_MIN, y, 0.0))


def test_the_stop_brakes_harder_where_the_stroke_ends_sooner():
    prm = FeedbackParams(stroke_max_m=0.19)
    law = HorizonLaw(prm)
    y0, v = 0.189, 0.2           # 1 mm of room at 0.2 m/s: 20 m/s², not the 5 m/s² of a stop
    law.load(0, [Element(y0, v, 0.0, 0.5)])
    law.step(0, y0)
    s = [law.step(n, y0) for n in range(1, 200)]
    assert max(x.y_d_m for x in s) == pytest.approx(y0 + v * v / (2 * 20.0), abs=1e-12)
    assert max(x.y_d_m for x in s) <= prm.stroke_max_m


def test_late_and_overtaken_commands():
    law = HorizonLaw(FeedbackParams())
    assert law.load(10, _ramp(10, HORIZON_MIN, 0.0, 0.1))
    for n in range(10, 40):
        law.step(n, 0.0)
    assert law.remaining(40) == HORIZON_MIN - 30
    new = [e._replace(u_a_v=1.0) for e in _ramp(35, HORIZON_MIN, 0.0, 0.1)]
    assert law.load(35, new)                # late: SYNCs 35-39 are past, 40 on are taken
    assert law.remaining(40) == HORIZON_MIN - 5
    assert not law.load(20, _ramp(20, HORIZON_MIN, 0.0, 0.1))     # overtaken: refused
    assert not law.load(35, new)                                    # a duplicate: refused
    s = law.step(40, 40 * T * 0.1)
    assert s.y_d_m == new[5].y_d_m and not s.stopping
    assert s.u_v == saturate(1.0 + (-(law.params.robust.k_p1 + 0.5 ** 2 / 40.0)) * s.p_mps, 10.0)


def _samples(n: int) -> list[LawStep]:
    return [LawStep(k, k * 1e-6, 0.0, 0.0, 0.0, 0.0, False) for k in range(n)]


def test_a_trajectory_that_began_at_a_sync_the_drive_ran_is_refused():
    """``start`` names the SYNC a horizon's trajectory begins at: a new one whose start the
    drive has run already (with the hold it held) would jump y_d there, and is refused; the
    same trajectory's later commands, and one that begins ahead, load."""
    law = HorizonLaw(FeedbackParams())
    assert law.load(0, _ramp(0, HORIZON_MIN, 0.0, 0.0))          # a hold: start 0
    for n in range(20):
        law.step(n, 0.0)
    assert not law.load(20, _ramp(20, HORIZON_MIN, 0.0, 0.1), start=15)
    assert law.discontinuous == 1 and law.remaining(20) == HORIZON_MIN - 20   # kept
    assert law.load(21, _ramp(21, HORIZON_MIN, 0.0, 0.1), start=40)   # begins ahead
    assert law.load(22, _ramp(22, HORIZON_MIN, 0.0, 0.1), start=40)   # the same one again
    law.step(20, 0.0)
    for n in range(21, 45):
        law.step(n, 0.0)
    assert law.load(45, _ramp(45, HORIZON_MIN, 0.0, 0.1), start=40)   # running it: its own
    assert law.discontinuous == 1


def test_the_ring_sends_what_was_not_acknowledged_oldest_first():
    ring = SampleRing(capacity=8)
    for s in _samples(6):
        ring.push(s)
    assert [s.sync for s in ring.pending(4)] == [0, 1, 2, 3]
    ring.ack(3)
    assert [s.sync for s in ring.pending(10)] == [4, 5]
    ring.ack(1)                                     # an overtaken acknowledgement: nothing
    assert [s.sync for s in ring.pending(10)] == [4, 5]
    for s in _samples(20)[6:]:
        ring.push(s)
    # full: the oldest 8 stay (what happened first), the newer are refused and counted
    assert [s.sync for s in ring.pending(100)] == list(range(4, 12)) and ring.overflow == 8


def test_reassembly_hands_on_each_sample_once_in_order():
    r = Reassembly()
    sync = lambda xs: [s.sync for s in xs]      # noqa: E731
    all_ = _samples(12)
    assert sync(r.take(all_[0:3])) == [0, 1, 2]
    assert sync(r.take(all_[1:5])) == [3, 4] and r.duplicates == 2
    assert sync(r.take([all_[6], all_[5]])) == [5, 6]                  # reordered within
    assert sync(r.take(all_[4:5])) == [] and r.duplicates == 3         # an overtaken answer
    assert sync(r.take(all_[9:11])) == [9, 10] and r.lost == 2          # 7, 8: no answer had them
    assert r.last == 10


@pytest.mark.parametrize("seed", range(5))
def test_answers_lost_duplicated_and_reordered_lose_no_sample(seed):
    """The drive answers each SYNC with its ring's pending samples (up to 20); the master
    acknowledges what it has; a third of the answers are lost, some duplicated, some overtaken."""
    rng = random.Random(seed)
    ring, r = SampleRing(capacity=256), Reassembly()
    delivered, in_flight = [], []
    for s in _samples(3000):
        ring.push(s)
        if r.last is not None:
            ring.ack(r.last)                        # the command carried the acknowledgement
        answer = ring.pending(20)
        if rng.random() > 0.33:
            in_flight.append(answer)
            if rng.random() < 0.1:
                in_flight.append(answer)            # duplicated
        if len(in_flight) > 1 and rng.random() < 0.2:
            in_flight[-1], in_flight[-2] = in_flight[-2], in_flight[-1]   # overtaken
        if in_flight and rng.random() < 0.9:
            delivered += r.take(in_flight.pop(0))
    while in_flight:
        delivered += r.take(in_flight.pop(0))
    delivered += r.take(ring.pending(256))
    assert [s.sync for s in delivered] == list(range(3000))
    assert r.lost == 0 and r.duplicates > 0


def test_lockstep_the_drive_computes_the_masters_u_to_the_digit():
    """The master's DCARC1 on the paper's sinusoid, lockstep: its u, and the u a drive computes
    from the element (y_d, ẏ_d, u_a, h) on its own position, are the same float every sample."""
    from arcdrive.service.law import Controller
    from arcdrive.service.law.dcarc import Dcarc, DcarcConfig
    from arcdrive.service.trajectory import Sine
    from arcdrive.twin import Stage

    cfg = DcarcConfig.dcarc1()
    ctrl, plant, traj = Controller(Dcarc(cfg)), Stage(), Sine(duration_s=3.0)
    prm = FeedbackParams(k1_per_s=cfg.k1_per_s, robust=cfg.robust, u_limit_v=10.0, period_s=T)
    drive = HorizonLaw(prm)
    y = plant.step(0.0)
    ctrl.reset(y)
    differ = 0
    for n in range(int(3.0 / T)):
        ref = traj.sample(n * T)
        cmd = ctrl.step(y, ref)
        u_master = saturate(cmd.u_V, 10.0)
        drive.load(n, [Element(ref.y_m, ref.v_mps, cmd.u_a_V, cmd.h_V)])
        s = drive.step(n, y)
        differ += s.u_v != u_master
        y = plant.step(u_master)
    assert differ == 0
    assert abs(s.e_m) < 20e-6             # and the run tracked: this compared a real loop


def test_a_frame_encodes_to_the_bytes_of_its_whole_message_and_refuses_the_same():
    """The master's hot path (``codec.encode_frame``) writes what ``codec.encode`` writes for
    the whole message; a bad element goes the generic way and is refused with its name."""
    import dataclasses
    import math

    import pytest

    from arcdrive.protocol import codec, samples
    from arcdrive.protocol.can.horizon import HorizonFrame
    from arcdrive.protocol.errors import EncodeError

    whole = samples.all_messages()["DriveHorizon"]
    flat = [v for e in whole.elements for v in (e.y_d_m, e.v_d_m_s, e.u_a_v, e.h_v)]
    frame = HorizonFrame(dataclasses.replace(whole, elements=()), flat)
    assert frame.message() == whole
    assert codec.encode_frame(frame, 7) == codec.encode(whole, 7)
    assert codec.decode(codec.encode_frame(frame, 7)).message == whole
    msg, columns = codec.horizon_columns(codec.encode_frame(frame, 7))
    assert msg == dataclasses.replace(whole, elements=())
    assert [tuple(c) for c in columns] == [tuple(flat[k::4]) for k in range(4)]
    bad = HorizonFrame(frame.head, flat[:2] + [math.inf] + flat[3:])
    with pytest.raises(EncodeError, match="u_a_v is inf"):
        codec.encode_frame(bad, 7)
