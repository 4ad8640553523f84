"""The daemon's loop in either cycle semantics against a batch run of the same law on the same
twin: lockstep is the ideal sampled loop (u_k from y_k), real time the cyclic synchronous one
(u_k from y_(k-1), applied from SYNC k), and real time split (the drive closes u_s on y_k, u_a
from θ̂ one cycle old). Fake clock: exact, no timing involved."""
from __future__ import annotations

import threading

import numpy as np
import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.config import load_config
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.law import Controller, make_law
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.clock import FakeClock
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.streaming.outbox import Outbox
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage

T = 0.4e-3
DURATION_S = 3.0


def daemon_run(clock: str, split: bool = False) -> list[m.TelemetrySample]:
    cfg = load_config({"loop": {"clock": clock, "split_every": 1},    # SYNC by SYNC
                       "stream": {"queue_size": 1_000_000},
                       "axes": {"x": {}}})
    core = AxisCore(cfg.axes[0], T)
    slot = AxisSlot(core, InProcessDrive(Stage()))
    out = Outbox(1_000_000)
    loop = ControlLoop([slot], cfg.loop, FakeClock(0.0), out, cfg.stream)
    core.split_ok = split
    slot.inbox.put((m.Enable(), 1))
    slot.inbox.put((m.Sinusoid(0.05, 4.0, 0.0, DURATION_S), 2))
    loop.run(threading.Event(), max_cycles=int(DURATION_S / T) + 200)
    rows = []
    while (item := out.take(0.0)) is not None:
        if item.kind == "telemetry":
            rows += item.message.samples
    assert not core.faults
    return [r for r in rows if r.flags & F.TRAJECTORY_ACTIVE]


def batch_run(delay: int) -> np.ndarray:
    """e_k of the law on the twin, u_k computed from y_(k - delay) and y_d at that sample."""
    traj = Sine(0.05, 4.0, 0.0, DURATION_S, 1.0)
    stage, law = Stage(), Controller(make_law("DCARC1", sample_period_s=T))
    law.reset(stage.read_m())
    ys, es = [stage.read_m()], []
    for k in range(round(DURATION_S / T)):
        j = max(k - delay, 0)
        cmd = law.step(ys[j], traj.sample(j * T))
        es.append(ys[k] - traj.sample(k * T).y_m)
        ys.append(stage.step(cmd.u_V))
    return np.array(es)


@pytest.mark.parametrize("clock, delay", [("lockstep", 0), ("realtime", 1)])
def test_the_loop_is_the_batch_run_of_its_semantics(clock, delay):
    rows = daemon_run(clock)
    e = np.array([r.y_m - r.y_d_m for r in rows])       # the rows are consistent in time
    ref = batch_run(delay)
    assert len(e) == len(ref)
    assert np.max(np.abs(e - ref)) < 1e-12
    # the rows' u is the command in force from the row's own sample on
    assert all(r.t_s == pytest.approx(r.cycle * T) for r in rows)


def test_a_synchronous_loop_costs_what_one_cycle_of_delay_costs():
    lock, sync = batch_run(0), batch_run(1)
    l2 = lambda e: float(np.sqrt(np.mean(e ** 2)))
    # measured on the 10 s paper sinusoid: 0.487 µm lockstep, 0.524 µm synchronous
    assert l2(lock) < l2(sync) < 1.5 * l2(lock)


def test_the_split_loop_is_the_delay_free_run_but_for_a_cycle_old_estimate():
    rows = daemon_run("realtime", split=True)
    e = np.array([r.y_m - r.y_d_m for r in rows])
    free, delayed = batch_run(0), batch_run(1)
    assert len(e) == len(free)
    l2 = lambda x: float(np.sqrt(np.mean(x ** 2)))
    # u_s on the drive's own position removes the cycle of delay; θ̂ one cycle older in u_a
    # costs next to nothing: within 2 % of the delay-free loop, below the synchronous one
    assert l2(e) < l2(delayed)
    assert abs(l2(e) - l2(free)) < 0.02 * l2(free)
    assert np.max(np.abs(e - free)) <= 1e-6 + 1e-12          # one encoder count at most
    assert np.mean(np.abs(e - free) > 1e-9) < 0.25           # 13 % of the samples, measured
