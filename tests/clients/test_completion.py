"""CompletionTracker and the nominal durations, on synthetic samples (sans-IO)."""
from __future__ import annotations

import math

import pytest

from arcdrive.clients.api.completion import (
    ENABLE_WITHIN_S, CompletionTracker, nominal_duration_s, p2p_duration_s,
)
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.protocol.messages import Move, MoveSequence, Sinusoid, TelemetrySample


def sample(k: int, flags: F, y_d: float = 0.0, e: float = 0.0) -> TelemetrySample:
    return TelemetrySample(k, k * 0.0004, y_d, y_d + e, e, 0.0, 0.0, flags)


def test_p2p_duration_trapezoid_and_triangle():
    assert p2p_duration_s(0.05, 0.5, 5.0) == pytest.approx(0.2)  # 0.1 cruise + 2 × 0.05 ramps
    assert p2p_duration_s(-0.01, 1.0, 1.0) == pytest.approx(2 * math.sqrt(0.01))  # triangle
    assert p2p_duration_s(0.0, 1.0, 1.0) == 0.0


def test_nominal_duration_of_each_trajectory():
    assert nominal_duration_s(Sinusoid(0.05, 4.0, 0.0, 7.5), None) == 7.5
    seq = MoveSequence((Move(0.05, 0.5, 5.0, 0.1), Move(0.0, 0.5, 5.0, 0.0)))
    assert nominal_duration_s(seq, 0.0) == pytest.approx(0.2 + 0.1 + 0.2)
    assert nominal_duration_s(Move(0.05, 0.5, 5.0, 0.3), None) == 0.3  # start unknown: dwell only


def test_done_when_the_active_flag_clears_after_being_set():
    tr = CompletionTracker(Move(0.05, 0.5, 5.0), 0.0)
    assert not tr.feed(sample(0, F.ENABLED))  # not yet started: not done, 0.2 s not elapsed
    assert not tr.feed(sample(1, F.ENABLED | F.TRAJECTORY_ACTIVE, e=3e-6))
    assert not tr.feed(sample(2, F.ENABLED | F.TRAJECTORY_ACTIVE, e=-5e-6))
    assert not tr.feed(sample(3, F.ENABLED, y_d=0.05, e=2e-6))  # the end, to be confirmed
    assert tr.feed(sample(4, F.ENABLED, y_d=0.05, e=1e-6))      # still enabled: it ran to its end
    r = tr.report()
    assert r.completed and r.samples == 5 and r.max_abs_e_m == 5e-6 and r.final_e_m == 1e-6
    assert r.duration_s == pytest.approx(4 * 0.0004) and tr.aborted is None


def test_done_by_elapsed_time_when_the_flag_never_shows():
    tr = CompletionTracker(Sinusoid(0.01, 1.0, 0.0, 0.002), None)
    assert not any(tr.feed(sample(k, F.ENABLED)) for k in range(6))  # 0 … 2.0 ms
    assert tr.feed(sample(6, F.ENABLED))  # past 2.0 ms, and still enabled


def test_samples_that_never_show_enabled_are_no_completion():
    """No drive: the samples stay disabled past the nominal duration. That is not a move done
    (it was reported as one, max |e| = 0), but one that never ran."""
    tr = CompletionTracker(Sinusoid(0.01, 4.0, 0.0, 0.002), 0.0)
    per_s = int(ENABLE_WITHIN_S / 0.0004)
    assert not any(tr.feed(sample(k, F.NONE)) for k in range(per_s))
    assert tr.feed(sample(per_s, F.NONE)) and not tr.faulted
    assert "did not reach OPERATION_ENABLED" in tr.aborted and "never ran" in tr.aborted


def test_a_disabled_sample_mid_trajectory_is_an_abort():
    tr = CompletionTracker(Sinusoid(0.01, 4.0, 0.0, 20.0), 0.0)
    tr.feed(sample(0, F.ENABLED | F.TRAJECTORY_ACTIVE))
    assert tr.feed(sample(1, F.NONE)) and not tr.faulted
    assert tr.aborted.startswith("the axis left OPERATION_ENABLED at t = 0.0004 s")


def test_a_safe_stop_in_the_synchronous_cycle_is_not_taken_for_the_end():
    """Synchronous cycle: the row where the safe stop begins keeps the previous command's
    ENABLED but no TRAJECTORY_ACTIVE (it looks like an end); the next row is disabled."""
    tr = CompletionTracker(Sinusoid(0.01, 4.0, 0.0, 20.0), 0.0)
    tr.feed(sample(0, F.ENABLED | F.TRAJECTORY_ACTIVE))
    assert not tr.feed(sample(1, F.ENABLED))
    assert tr.feed(sample(2, F.NONE)) and tr.aborted is not None


def test_disabled_samples_while_the_drive_walks_to_enabled_are_waited_through():
    tr = CompletionTracker(Move(0.05, 0.5, 5.0), 0.0)
    assert not any(tr.feed(sample(k, F.NONE)) for k in range(4))     # the CiA 402 walk
    assert not tr.feed(sample(4, F.ENABLED | F.TRAJECTORY_ACTIVE))
    assert not tr.feed(sample(5, F.ENABLED, y_d=0.05))
    assert tr.feed(sample(6, F.ENABLED, y_d=0.05)) and tr.aborted is None


def test_a_fault_flag_ends_it_as_a_fault():
    tr = CompletionTracker(Move(0.05, 0.5, 5.0), 0.0)
    tr.feed(sample(0, F.ENABLED | F.TRAJECTORY_ACTIVE))
    assert tr.feed(sample(1, F.FAULT)) and tr.faulted


def test_unknown_start_is_taken_from_the_first_sample():
    # accepted before any telemetry reached the client: the first sample after acceptance
    # tells where the move starts, so an idle first sample is not mistaken for the end
    tr = CompletionTracker(Move(0.05, 0.5, 5.0))
    assert not tr.feed(sample(0, F.ENABLED))
    assert tr.expected_s == pytest.approx(0.2)
    assert not tr.feed(sample(1, F.ENABLED | F.TRAJECTORY_ACTIVE))
    assert not tr.feed(sample(2, F.ENABLED, y_d=0.05))
    assert tr.feed(sample(3, F.ENABLED, y_d=0.05))


def _accepted():
    from arcdrive.protocol.enums import EventKind
    from arcdrive.protocol.messages import Event
    return Event(0.0, EventKind.COMMAND_ACCEPTED)


def test_a_pause_in_telemetry_shorter_than_the_stale_limit_is_waited_through():
    """A lockstep loop on a loaded machine pauses (the demo waits STALL_S); the wait goes on
    when the telemetry comes back, and times out naming the limit when it does not."""
    import threading

    from arcdrive.clients.api.watch import Watch
    from arcdrive.protocol.errors import TransportTimeout
    from arcdrive.protocol.messages import Telemetry

    watch = Watch()
    move = Move(0.05, 0.5, 5.0)
    late = threading.Timer(0.3, lambda: watch.on_telemetry(0, Telemetry((
        sample(1, F.ENABLED | F.TRAJECTORY_ACTIVE), sample(2, F.ENABLED, y_d=0.05),
        sample(3, F.ENABLED, y_d=0.05)))))
    late.start()
    report = watch.until_done(CompletionTracker(move, 0.0), _accepted(), 1, 10.0, "k", stale_s=5.0)
    assert report.completed
    with pytest.raises(TransportTimeout, match="no telemetry on k for 0.1 s"):
        Watch().until_done(CompletionTracker(move, 0.0), _accepted(), 1, 10.0, "k", stale_s=0.1)


def test_the_wait_names_the_daemon_shutdown_and_a_disable():
    from arcdrive.clients.api.watch import Watch
    from arcdrive.protocol.enums import EventKind, MessageType
    from arcdrive.protocol.errors import TrajectoryAborted
    from arcdrive.protocol.messages import Event, Telemetry

    sine = Sinusoid(0.01, 4.0, 0.0, 20.0)
    for event, says in ((Event(0.0008, EventKind.SHUTDOWN), "stopped by the daemon's shutdown"),
                        (Event(0.0008, EventKind.COMMAND_ACCEPTED, command=MessageType.DISABLE,
                               command_seq=12), "disabled by a Disable command (seq 12)")):
        watch = Watch()
        watch.on_telemetry(0, Telemetry((sample(1, F.ENABLED | F.TRAJECTORY_ACTIVE),
                                         sample(2, F.NONE))))   # the disabled sample first
        watch.queue.put(("event", event))                      # and the event after it
        with pytest.raises(TrajectoryAborted) as err:
            watch.until_done(CompletionTracker(sine, 0.0), _accepted(), 3, 5.0, "k")
        text = str(err.value)
        assert "did not run to its end: the axis left OPERATION_ENABLED at t = 0.0008 s" in text
        assert says in text
    watch = Watch()                                             # the event alone ends it too
    watch.queue.put(("event", Event(0.5, EventKind.SHUTDOWN)))
    with pytest.raises(TrajectoryAborted, match="stopped by the daemon's shutdown at t = 0.5000 s"):
        watch.until_done(CompletionTracker(sine, 0.0), _accepted(), 3, 5.0, "k")
