"""Waiting for a trajectory's end (sans-IO: the watch's queue fed by hand). Without an explicit
wall-time bound the wait is bounded on the loop's own clock: a lockstep loop that a loaded
machine slows is waited for while it advances, a loop whose trajectory never ends is not. A
pause in the telemetry asks the daemon's Status (a fake probe here) before the wait gives up."""
import threading
import time

import pytest

from arcdrive.clients.api.completion import CompletionTracker
from arcdrive.clients.api.watch import SILENT_PROBES, Watch
from arcdrive.protocol.enums import ControlLaw, DriveState, EventKind, Fault, SampleFlags as F
from arcdrive.protocol.errors import DriveFault, TransportTimeout
from arcdrive.protocol.messages import Event, LoopStats, Move, Status, Telemetry, TelemetrySample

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
    # samples after acceptance (t = 0): cycles 1..501: 500 the first one at rest, 501 still
    # enabled, which confirms that the trajectory ran to its end
    assert report.completed and report.samples == 501
    assert report.duration_s == pytest.approx(500 * T_S)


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


# Telemetry is best effort; a pause in it asks the daemon's Status (a query) before giving up.
def status(t_s: float, faults: Fault = Fault.NONE) -> Status:
    state = DriveState.FAULT if faults else DriveState.OPERATION_ENABLED
    return Status(t_s, state, faults, ControlLaw.DCARC1, LoopStats(T_S, 0.0, 0, 0, int(t_s / T_S)))


class Probe:
    def __init__(self, answer):
        self.answer, self.asked = answer, 0

    def __call__(self) -> Status:
        self.asked += 1
        if isinstance(self.answer, Exception):
            raise self.answer
        return self.answer


def test_a_pause_in_the_telemetry_is_waited_for_while_the_daemon_answers():
    # 10 batches, then 0.35 s of silence (three stale times of 0.1 s), then the rest of the move
    watch, probe = Watch(), Probe(status(0.1))
    batches = [batch(50 * i, 50, active=50 * i < 500) for i in range(12)]
    t = feed(watch, batches[:5], 0.0)
    t.join()
    later = threading.Timer(0.35, lambda: [watch.on_telemetry(0, b) for b in batches[5:]])
    later.start()
    report = watch.until_done(CompletionTracker(MOVE, 0.0), accepted(), 7, 5.0, "x/telemetry",
                              stale_s=0.1, probe=probe)
    later.join()
    assert report.completed and report.samples == 501
    assert report.telemetry_pauses == probe.asked and 3 <= probe.asked <= 4


@pytest.mark.parametrize(("answer", "error", "says"), [
    (TransportTimeout("no reply to the STATUS query in 1 s"), TransportTimeout,
     "no telemetry on x/telemetry for 0.1 s while waiting for the trajectory to end, and no "
     "answer to a status query: no reply to the STATUS query in 1 s"),
    (status(0.05, Fault.FEEDBACK_WATCHDOG), DriveFault,
     "fault raised during the trajectory (seq 7): FEEDBACK_WATCHDOG (read from a status query: "
     "the telemetry had stopped reaching this client)"),
    (status(0.5), TransportTimeout,          # the loop is 0.5 s on: beyond the 0.3 s loop bound
     "the trajectory (seq 7) had not ended after 0.3 s of the loop's time; raise "
     "--wait-timeout-s if it is that long"),
])
def test_a_pause_ends_the_wait_when_the_status_says_so(answer, error, says):
    watch, probe = Watch(), Probe(answer)
    feed(watch, [batch(0, 50, active=True)], 0.0).join()
    with pytest.raises(error) as err:
        watch.until_done(CompletionTracker(MOVE, 0.0), accepted(), 7, 5.0, "x/telemetry",
                         loop_limit_s=0.3, stale_s=0.1, probe=probe)
    assert str(err.value) == says and probe.asked == 1


def test_telemetry_that_never_returns_is_an_error_though_the_daemon_answers():
    watch, probe = Watch(), Probe(status(0.05))
    feed(watch, [batch(0, 50, active=True)], 0.0).join()
    start = time.monotonic()
    with pytest.raises(TransportTimeout) as err:
        watch.until_done(CompletionTracker(MOVE, 0.0), accepted(), 7, 5.0, "x/telemetry",
                         stale_s=0.1, probe=probe)
    assert probe.asked == SILENT_PROBES and time.monotonic() - start < 2.0
    assert str(err.value).startswith(f"no telemetry on x/telemetry for {SILENT_PROBES * 0.1:g} s")
    assert "although the daemon answers status queries" in str(err.value)


def test_faults_raised_together_are_all_named_whichever_comes_first():
    # an E-stop reaches the drive (which latches FAULT) and the daemon (EMERGENCY_STOP): the
    # drive's fault may be heard first; both are named, in order. One raised past the gathering
    # window is not.
    watch = Watch()
    watch.queue.put(("event", Event(0.1, EventKind.FAULT_RAISED, faults=Fault.DRIVE_FAULT,
                                    text="the drive reports FAULT")))
    watch.queue.put(("telemetry", batch(0, 5, active=True)))
    watch.queue.put(("event", Event(0.1004, EventKind.FAULT_RAISED, faults=Fault.EMERGENCY_STOP,
                                    text="emergency stop")))
    late = threading.Timer(1.0, watch.queue.put, (("event", Event(
        0.5, EventKind.FAULT_RAISED, faults=Fault.TRACKING_ERROR, text="later")),))
    late.start()
    said = fault_text(watch)
    late.cancel()
    assert said == ("fault raised during the trajectory (seq 7): DRIVE_FAULT: the drive "
                    "reports FAULT; then EMERGENCY_STOP: emergency stop")


def fault_text(watch: Watch, **kw) -> str:
    """What the DriveFault that ends the wait for seq 7 says."""
    with pytest.raises(DriveFault) as err:
        watch.until_done(CompletionTracker(MOVE, 0.0), accepted(), 7, 5.0, "x/telemetry", **kw)
    return str(err.value)


def faulted_watch() -> Watch:
    """A watch fed five running samples, then one that flags FAULT."""
    watch = Watch()
    watch.queue.put(("telemetry", batch(0, 5, active=True)))
    watch.queue.put(("telemetry", Telemetry(
        (TelemetrySample(5, 5 * T_S, 0.0, 0.0, 0.0, 0.0, 0.0, F.FAULT),))))
    return watch


def test_a_fault_the_samples_show_first_is_named_by_the_event_that_follows():
    # the telemetry that flags FAULT races the FAULT_RAISED event; when the samples win, the
    # wait waits for the event (EXPLAIN_S) and names the fault from it
    watch = faulted_watch()
    later = threading.Timer(0.2, watch.queue.put, (("event", Event(
        0.002, EventKind.FAULT_RAISED, faults=Fault.TRACKING_ERROR, text="|e| 120 µm")),))
    later.start()
    said = fault_text(watch)
    later.join()
    assert said == "fault raised during the trajectory (seq 7): TRACKING_ERROR: |e| 120 µm"


def test_a_fault_whose_event_never_comes_is_named_by_a_status_query():
    probe = Probe(status(0.002, Fault.TRACKING_ERROR))
    said = fault_text(faulted_watch(), probe=probe)
    assert said == ("the drive faulted during the trajectory (seq 7) at t = 0.0020 s: "
                    "TRACKING_ERROR (read from a status query); see `arcdrive status`, "
                    "then clear the fault")
    assert probe.asked == 1
