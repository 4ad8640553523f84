"""The drive's half of DCARC (protocol.can.horizon) and the sample backfill
(protocol.can.backfill): horizon exhaustion, late and overtaken commands, every sample once and
in order, and the lockstep equivalence with the master's own law."""
from __future__ import annotations

import math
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
    flat = [v for e in whole.elements for v in (e.y_d_m, e.v_d_m_s, e.u_a_v, e.h_v, e.g_v_per_m)]
    frame = HorizonFrame(dataclasses.replace(whole, elements=()), flat)
    assert frame.message() == whole
    assert codec.encode_frame(frame, 7) == codec.encode(whole, 7)
    assert codec.decode(codec.encode_frame(frame, 7)).message == whole
    msg, columns = codec.horizon_columns(codec.encode_frame(frame, 7))
    assert msg == dataclasses.replace(whole, elements=())
    assert [tuple(c) for c in columns] == [tuple(flat[k::5]) for k in range(5)]
    bad = HorizonFrame(frame.head, flat[:2] + [math.inf] + flat[3:])
    with pytest.raises(EncodeError, match="u_a_v is inf"):
        codec.encode_frame(bad, 7)



@pytest.mark.parametrize("bad", [(math.inf, -math.inf), (math.nan, 0.0), (math.inf, 0.0)])
def test_non_finite_elements_are_refused_whether_or_not_they_cancel_in_a_sum(bad):
    """The fast paths tell finiteness by a column's sum: +inf beside -inf sums to NaN, not to
    a number, so it is refused like a NaN or a lone infinity, encoding and decoding alike."""
    import dataclasses
    import struct

    from arcdrive.protocol import codec, samples
    from arcdrive.protocol.can.horizon import HorizonFrame
    from arcdrive.protocol.errors import DecodeError, EncodeError

    whole = samples.all_messages()["DriveHorizon"]
    flat = [v for e in whole.elements for v in (e.y_d_m, e.v_d_m_s, e.u_a_v, e.h_v, e.g_v_per_m)]
    assert len(flat) >= 10, "two elements: the bad pair goes in one column"
    flat[2], flat[7] = bad                     # u_a of the first two elements
    with pytest.raises(EncodeError, match="u_a_v is"):
        codec.encode_frame(HorizonFrame(dataclasses.replace(whole, elements=()), flat), 3)
    good = codec.encode(whole, 3)
    at = len(good) - 8 * len(flat)             # the elements: the payload's last doubles
    raw = good[:at] + struct.pack(f"<{len(flat)}d", *flat)
    assert codec.horizon_columns(raw) is None
    with pytest.raises(DecodeError, match="u_a_v is"):
        codec.decode(raw)


def test_no_fields_range_lets_in_range_values_sum_beyond_a_float():
    """What makes finiteness by a sum exact: the widest range of a column-checked field, times
    the most rows, stays far below the largest float."""
    import sys

    from arcdrive.protocol.fastpath import RealItemsArray, RowItemsArray, TelemetryArray
    from arcdrive.protocol.fields import Real
    from arcdrive.protocol.payloads import CODECS

    shapes = [s for s in CODECS.values()
              if isinstance(s, (RealItemsArray, RowItemsArray, TelemetryArray))]
    assert len(shapes) == 3
    for shape in shapes:
        widest = max(max(abs(r.lo), abs(r.hi)) for r in shape.item_record.fields
                     if isinstance(r, Real))
        assert widest * shape.count_max < sys.float_info.max / 1e6, type(shape).__name__

def _u_a_of(step: LawStep, h_v: float, prm: FeedbackParams) -> float:
    """u_a as the drive formed it: u less its u_s (no saturation in these runs)."""
    from arcdrive.protocol.can.horizon import robust_u
    return step.u_v - robust_u(step.p_mps, h_v, prm.robust)


def test_the_drive_adds_eq_31_of_the_samples_u_as_theta_lacks_by_hand():
    """u_a − g (e − e_{first−1} + k₁T Σ (e_{j−1} + e_j)/2) over the SYNCs from the command's
    ack on, at most UNSEEN_MAX of them; nothing with g = 0."""
    from arcdrive.protocol.can.horizon import UNSEEN_MAX
    prm = FeedbackParams(k1_per_s=400.0, u_limit_v=100.0, period_s=T)   # k₁T = 0.16
    law = HorizonLaw(prm)
    law.load(10, [Element(0.0, 0.0, 1.0, 0.5, 1000.0)] * 40, ack=11)
    got = [_u_a_of(law.step(n, y), 0.5, prm) for n, y in ((10, 1e-6), (11, 2e-6), (12, 4e-6))]
    # SYNC 10: no sample before it was run; 11: e 1 -> 2 µm; 12: 1, 2, 4 µm
    assert got[0] == 1.0
    assert got[1] == pytest.approx(1.0 - 1000.0 * (1e-6 + 0.16 * 1.5e-6), abs=1e-12)
    assert got[2] == pytest.approx(1.0 - 1000.0 * (3e-6 + 0.16 * 4.5e-6), abs=1e-12)
    law.load(13, [Element(0.0, 0.0, 1.0, 0.5, 1000.0)] * 30, ack=13)   # θ̂ holds 11 and 12 now
    got = _u_a_of(law.step(13, 4e-6), 0.5, prm)
    assert got == pytest.approx(1.0 - 1000.0 * (0.0 + 0.16 * 4e-6), abs=1e-12)
    for n in range(14, 14 + 2 * UNSEEN_MAX):                       # e grows 1 µm a SYNC
        got = _u_a_of(law.step(n, (n - 9) * 1e-6), 0.5, prm)
    # the window: the last UNSEEN_MAX samples and the one before them
    es = [(k - 9) * 1e-6 for k in range(n - UNSEEN_MAX, n + 1)]
    expected = es[-1] - es[0] + 0.16 * (sum(es) - 0.5 * (es[0] + es[-1]))
    assert got == pytest.approx(1.0 - 1000.0 * expected, abs=1e-12)
    plain = HorizonLaw(prm)
    plain.load(10, [Element(0.0, 0.0, 1.0, 0.5)] * 5, ack=10)
    assert [_u_a_of(plain.step(n, n * 1e-6), 0.5, prm) for n in (10, 11, 12)] == [1.0] * 3


@pytest.mark.parametrize("late", [2, 5, 10])
def test_the_drive_forms_u_a_as_the_masters_newest_theta_would_have(late):
    """The master's DCARC1 on the paper's sinusoid: u_a from θ̂ ``late`` samples old, moved on
    by the drive with g = φ_dᵀΓφ_d (the θ̂ at a bound left out), against u_a from the θ̂ the
    master has after adapting on this SYNC's own sample: the drive's error is at most 1 % of
    the error of the old θ̂ alone (seen: 0.02 %, 0.08 %, 0.23 % at 2, 5, 10)."""
    import numpy as np

    from arcdrive.service.law import Controller
    from arcdrive.service.law.dcarc import Dcarc, DcarcConfig
    from arcdrive.service.trajectory import Sine
    from arcdrive.twin import Stage

    cfg = DcarcConfig.dcarc1()
    ctrl, plant, traj = Controller(Dcarc(cfg)), Stage(), Sine(duration_s=2.0)
    gamma, lo, hi = (np.array(v) for v in (cfg.all_gamma, cfg.all_min, cfg.all_max))
    prm = FeedbackParams(k1_per_s=cfg.k1_per_s, robust=cfg.robust, u_limit_v=100.0, period_s=T)
    drive = HorizonLaw(prm)
    y = plant.step(0.0)
    ctrl.reset(y)
    thetas = [np.array(ctrl.theta)]            # thetas[k + 1]: θ̂ after sample k
    old_err, drive_err = [], []
    for n in range(int(2.0 / T)):
        ref = traj.sample(n * T)
        cmd = ctrl.step(y, ref)
        thetas.append(np.array(ctrl.theta))
        phi, h = ctrl.law.desired(ref)
        ack = max(n - late, 0)                 # θ̂ adapted on the samples before ack
        th = thetas[ack]
        phi = np.array(phi)
        g = float((phi * phi) @ (gamma * ((th > lo) & (th < hi))))
        u_a_old = -float(phi @ th)
        drive.load(n, [Element(ref.y_m, ref.v_mps, u_a_old, h, g)], ack=ack)
        s = drive.step(n, y)
        if n * T > 0.5:
            old_err.append(u_a_old - cmd.u_a_V)
            drive_err.append(_u_a_of(s, h, prm) - cmd.u_a_V)
        y = plant.step(cmd.u_V)
    rms = lambda v: float(np.sqrt(np.mean(np.square(v))))   # noqa: E731
    assert rms(old_err) > 1e-4                 # the old θ̂ alone is off by something
    assert rms(drive_err) <= 0.01 * rms(old_err), (rms(drive_err), rms(old_err))
