"""Waiting for a trajectory's end (sans-IO: the watch's queue fed by hand). Without an explicit
wall-time bound the wait is bounded on the loop's own clock: a lockstep loop that a loaded
machine slows is waited for while it advances, a loop whose trajectory never ends is not."""
import threading
import time

import pytest

from arcdrive.clients.api.completion import CompletionTracker
from arcdrive.clients.api.watch import Watch
from arcdrive.protocol.enums import EventKind, SampleFlags as F
from arcdrive.protocol.errors import TransportTimeout
from arcdrive.protocol.messages import Event, Move, Telemetry, TelemetrySample

T_S = 0.0004
MOVE = Move(0.05, 0.5, 5.0)          # 0.2 s nominal (a trapezoid: 0.1 s cruise, two 0.05 ramps)


def batch(k0: int, n: int, active: bool) -> Telemetry:
    flags = F.ENABLED | (F.TRAJECTORY_ACTIVE if active else F.NONE)
    return Telemetry(tuple(TelemetrySample(k, k * T_S, 0.0, 0.0, 0.0, 0.0, 0.0, flags)
                           for k in range(k0, k0 + n)))


def accepted() -> Event:
    return Event(0.0, EventKind.COMMAND_ACCEPTED, command=1, command_seq=7)


def feed(watch: Watch, batches, pause_s: float) -> threading.Thread:
    def run():
        for b in batches:
            time.sleep(pause_s)
            watch.on_telemetry(0, b)
    t = threading.Thread(target=run)
    t.start()
    return t


def test_a_slow_loop_is_waited_for_while_it_advances():
    # batches of 20 cycles (8 ms of loop time) 50 ms of wall time apart: the move ends at
    # cycle 500 (loop time 0.2 s), 25 batches in, 1.25 s of wall time against a 0.5 s loop bound
    watch = Watch()
    batches = [batch(20 * i, 20, active=20 * i < 500) for i in range(30)]
    t = feed(watch, batches[:26], 0.05)
    report = watch.until_done(CompletionTracker(MOVE, 0.0), accepted(), 7, None, "x/telemetry",
                              loop_limit_s=0.5)
    t.join()
    # samples after acceptance (t = 0): cycles 1..500, the last the first one at rest
    assert report.completed and report.samples == 500
    assert report.duration_s == pytest.approx(499 * T_S)


def test_a_trajectory_that_does_not_end_in_loop_time_is_given_up():
    watch = Watch()
    # active for ever: past the 0.1 s loop bound (250 cycles) the wait ends, naming loop time
    t = feed(watch, [batch(50 * i, 50, active=True) for i in range(8)], 0.0)
    with pytest.raises(TransportTimeout) as err:
        watch.until_done(CompletionTracker(MOVE, 0.0), accepted(), 7, None, "x/telemetry",
                         loop_limit_s=0.1)
    t.join()
    assert str(err.value) == ("the trajectory (seq 7) had not ended after 0.1 s of the loop's "
                              "time; raise --wait-timeout-s if it is that long")


def test_an_explicit_bound_is_wall_time():
    watch = Watch()
    t = feed(watch, [batch(10 * i, 10, active=True) for i in range(6)], 0.1)
    start = time.monotonic()
    with pytest.raises(TransportTimeout) as err:
        watch.until_done(CompletionTracker(MOVE, 0.0), accepted(), 7, 0.3, "x/telemetry")
    t.join()
    assert 0.3 <= time.monotonic() - start < 2.0
    assert str(err.value) == ("the trajectory (seq 7) had not ended after 0.3 s; raise "
                              "--wait-timeout-s if it is that long")
