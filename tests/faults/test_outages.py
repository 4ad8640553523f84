"""Outages of whole processes against ``arcdrive serve`` (subprocess): the twin killed and
restarted and the zenoh router stopped and restarted (lockstep, so the 3-cycle watchdog is
exact: in real time on this loaded 2-core machine, timing alone loses 3+ frames in a row several
times a second, FAULTS.md), and a client flooding commands (real time, watchdog 100 cycles = 40 ms)."""
from __future__ import annotations

import time

import pytest
import zenoh

from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import DriveState, EventKind, Fault, Reason
from arcdrive.protocol.enums import SampleFlags as F

from fault_rig import Client, deployed_realtime, start_daemon, start_twin
from zenoh_peer import zconf
from host_watch import require
from netports import free_port

T = 0.4e-3
E_RECOVERED_MAX_M = 100e-6   # a 10 mm move after recovery, in real time: the recovery is the claim
                             # here; a host stall of 2-10 ms during it adds tens of µm (20.0 µm seen
                             # once in a full suite), and tracking quality has its own benchmark


def fault_events(client):
    with client.cond:
        return [e for e in client.got["events"] if e.kind is EventKind.FAULT_RAISED]


def recover_and_track(client, timeout_s=20.0):
    """ClearFault, Enable, a 10 mm move: accepted, enabled, at the target within 5 µm.

    The links may take a moment to carry feedback steadily again after an outage; until they
    do, the watchdog may fault the axis again between the Enable and the Move, which is then
    refused as not allowed (the state) or as a fault. Either is the safe answer, and an operator
    clears again: so does this, until ``timeout_s``. Any other refusal fails at once."""
    deadline, tries = time.monotonic() + timeout_s, 0
    while True:
        tries += 1
        ev = client.command(m.ClearFault())
        time.sleep(0.1)
        ev = client.command(m.Enable())
        if ev.kind is EventKind.COMMAND_ACCEPTED and client.wait_for(
                lambda g: g["status"] and g["status"][-1].state is DriveState.OPERATION_ENABLED
                and not g["status"][-1].faults, 2):
            y = client.samples()[-1].y_d_m
            target = max(min(y + 0.01, 0.15), -0.15)
            ev = client.command(m.Move(target, 0.05, 0.5))
            if ev.kind is EventKind.COMMAND_ACCEPTED:
                break
            assert ev.reason in (Reason.NOT_ALLOWED_IN_STATE, Reason.FAULT_ACTIVE), ev
        assert time.monotonic() < deadline, f"did not recover in {tries} tries: {ev}"
    print(f"\nrecovered on try {tries}")
    n0 = client.samples()[-1].cycle
    assert client.wait_for(lambda g: any(abs(s.y_m - target) < 5e-6 and s.cycle > n0 + 1000
                                         for s in g["telemetry"][-1].samples), 20)
    moved = [s for s in client.samples() if s.cycle > n0 and s.flags & F.TRAJECTORY_ACTIVE]
    e_max = max(abs(s.e_m) for s in moved)
    print(f"\nafter recovery: 10 mm move, max |e| {e_max * 1e6:.0f} µm (real time)")
    assert e_max < E_RECOVERED_MAX_M


@pytest.mark.slow
def test_twin_crash_faults_within_3_cycles_stays_faulted_then_recovers(tmp_path):
    port = free_port()
    made = []
    try:
        daemon = start_daemon(tmp_path, listen=[f"tcp/127.0.0.1:{port}"], clock="lockstep")
        made.append(daemon.kill)
        twin = start_twin(tmp_path, port)
        made.append(twin.kill)
        client = Client([f"tcp/127.0.0.1:{port}"])
        made.append(client.close)
        client.wait_matched()
        client.wait_drive()
        assert client.command(m.Enable()).kind is EventKind.COMMAND_ACCEPTED
        assert client.command(m.Sinusoid(0.02, 4.0, 0.0, 60.0)).kind is EventKind.COMMAND_ACCEPTED
        time.sleep(1.0)
        twin.kill()                                          # SIGKILL: no goodbye
        assert client.wait_for(lambda g: any(e.kind is EventKind.FAULT_RAISED for e in g["events"]), 10)
        [fault] = fault_events(client)
        assert fault.faults == Fault.FEEDBACK_WATCHDOG
        assert client.wait_for(lambda g: any(s.flags & F.FAULT for t in g["telemetry"]
                                             for s in t.samples), 10)
        s = client.samples()
        k = round(fault.t_s / T)
        run_up = [x for x in s if x.cycle <= k][-3:]         # the 3 cycles up to the fault
        assert all(x.flags & F.FEEDBACK_STALE for x in run_up)
        assert all(x.u_v == 0.0 for x in s if x.cycle >= k)
        # stays faulted, with or without a twin
        assert client.command(m.Enable()).reason is Reason.FAULT_ACTIVE
        twin = start_twin(tmp_path, port, name="twin2")
        made.append(twin.kill)
        time.sleep(0.5)
        assert client.status().faults == Fault.FEEDBACK_WATCHDOG
        assert client.command(m.Enable()).reason is Reason.FAULT_ACTIVE
        recover_and_track(client)
        logs = daemon.logs()
        assert [r for r in logs if r["msg"] == "fault raised" and "FEEDBACK_WATCHDOG" in r["faults"]]
        assert [r for r in logs if r["msg"] == "fault cleared"]
    finally:
        for close in reversed(made):
            close()


@pytest.mark.slow
def test_router_restart_faults_safely_and_recovers_on_clear_fault(tmp_path):
    """Daemon, twin and client are zenoh clients of a router (a session in router mode in this
    process). A router restart takes far longer than the watchdog's 3 cycles (1.2 ms), so the
    daemon faults; once the sessions reconnect, ClearFault and Enable bring tracking back."""
    port = free_port()
    ep = f"tcp/127.0.0.1:{port}"
    made = []
    router = zenoh.open(zconf(listen=[ep], mode="router"))
    try:
        daemon = start_daemon(tmp_path, connect=[ep], mode="client", clock="lockstep")
        made.append(daemon.kill)
        twin = start_twin(tmp_path, port, mode="client")
        made.append(twin.kill)
        client = Client([ep], mode="client")
        made.append(client.close)
        client.wait_matched()
        client.wait_drive()
        assert client.command(m.Enable()).kind is EventKind.COMMAND_ACCEPTED
        assert client.wait_for(lambda g: g["status"] and g["status"][-1].state is
                               DriveState.OPERATION_ENABLED, 10)
        router.close()
        t_down = time.monotonic()
        time.sleep(1.0)
        router = zenoh.open(zconf(listen=[ep], mode="router"))
        # the fault event was published while nobody could hear it: ask for the status once
        # the sessions are back (zenoh clients retry their connect endpoint)
        status, deadline = None, time.monotonic() + 30
        while status is None and time.monotonic() < deadline:
            replies = client.query_raw(codec.encode(m.Query(1)), timeout_s=1.0)
            status = replies[0] if replies else None
        assert status is not None, "the client never reached the daemon again"
        print(f"\nrouter restart: status answered again {time.monotonic() - t_down:.1f} s after "
              f"the router stopped: {status.state.name} {status.faults!r}")
        assert status.faults == Fault.FEEDBACK_WATCHDOG and status.state is DriveState.FAULT
        assert daemon.p.poll() is None
        logs = daemon.logs()
        assert any(r["msg"] == "fault raised" for r in logs)
        assert client.status().faults == Fault.FEEDBACK_WATCHDOG   # stays faulted
        recover_and_track(client, 30)
        print(f"\nrouter restart: recovered {time.monotonic() - t_down:.1f} s after the router stopped")
    finally:
        for close in reversed(made):
            close()
        router.close()


@pytest.mark.slow
def test_a_command_flood_is_bounded_counted_and_the_loop_is_not_starved(tmp_path, host_stalls):
    """Containment, not the loop's rate: that is measured by `make bench-flood` (BENCHMARKS.md).
    Here the loop must not be starved: its time keeps up with the wall clock and most cycles run
    on time. The bound on overruns is the margin a shared 2-core machine needs (3-4 % seen idle;
    other suites running beside it push it far higher), so it is no rate claim. The
    timing checks alone may be excused by the host's stalls of the virtual CPUs (in 1 of 3
    bare-clone runs on a slow host): an expected failure that names
    them; the counts never are."""

    port = free_port()
    made = []
    try:
        # as deployed (deploy/axis-x.toml, deploy/twin-x.toml): the loop thread pinned and
        # SCHED_FIFO, the daemon's other threads and the twin's SCHED_FIFO below it, where
        # permitted, so a flooding client on the same two cores cannot starve the loop or its
        # feedback. Without the last two (only the loop thread real time), the axis faulted
        # 140-710 cycles into the flood in 8 runs of 8 (6 FEEDBACK_WATCHDOG, the
        # twin's answers gone for 40 ms; 2 TRACKING_ERROR), once (random order, seed 8) before
        # any trajectory had started; with them, in none of 13.
        loop_rt, node_rt = deployed_realtime()
        daemon = start_daemon(tmp_path, listen=[f"tcp/127.0.0.1:{port}"], watchdog_s=0.04,
                              extra=loop_rt)
        made.append(daemon.kill)
        twin = start_twin(tmp_path, port, node_extra=node_rt)
        made.append(twin.kill)
        client = Client([f"tcp/127.0.0.1:{port}"])
        made.append(client.close)
        client.wait_matched()
        client.wait_drive()
        assert client.command(m.Enable()).kind is EventKind.COMMAND_ACCEPTED
        time.sleep(0.5)
        before = client.counters()
        tq0 = time.monotonic()
        s0 = client.status()
        t0 = time.monotonic()
        flood = [m.Move(0.5, 0.1, 1.0), m.Move(0.01, 0.05, 0.5), m.Hold(), m.Enable(),
                 m.Sinusoid(0.05, 150.0, 0.0, 1.0), m.Move(-0.01, 0.05, 0.5)]
        sent = 0
        while sent < 20_000 and time.monotonic() - t0 < 10.0:
            client.send(flood[sent % len(flood)])
            sent += 1
        flood_s = time.monotonic() - t0
        time.sleep(1.0)
        s1 = client.status()
        tq1 = time.monotonic()
        after = client.counters()
        assert daemon.p.poll() is None
        dt = s1.t_s - s0.t_s
        cycles = s1.stats.cycles - s0.stats.cycles
        overruns = s1.stats.overruns - s0.stats.overruns
        received = after["intake_received"] - before["intake_received"]
        rejected = after["intake_rejected"] - before["intake_rejected"]
        busy = after["intake_busy"] - before["intake_busy"]
        dropped = after["intake_flood_dropped"] - before["intake_flood_dropped"]
        print(f"\nflood: {sent} commands in {flood_s:.2f} s; loop {cycles} cycles in {dt:.2f} s "
              f"({cycles / dt:.0f} Hz, overruns {overruns}, missed feedback "
              f"{s1.stats.missed_feedback - s0.stats.missed_feedback}); rejected {rejected:.0f}, "
              f"busy {busy:.0f}, dropped undecoded {dropped:.0f}, events held back {after['intake_events_suppressed']:.0f}, "
              f"outbox dropped {after['outbox_dropped']:.0f}")
        # the loop was not starved: loop time kept up with the wall clock and most cycles ran on
        # time (a sanity bound, not a performance target: those are in `make bench`)
        require(host_stalls, dt == pytest.approx(tq1 - tq0, rel=0.35),
                f"loop {dt:.2f} s in {tq1 - tq0:.2f} s of wall time")
        require(host_stalls, overruns / cycles < 0.5,        # starved would be most cycles late
                f"{overruns} overruns in {cycles} cycles")
        # what the drain did not read stayed in zenoh's ring (oldest dropped there, uncounted)
        assert 0 < received <= sent
        assert dropped > 0 and rejected > 0     # beyond the session's budget: counted, undecoded
        accounted = dropped + rejected + sum(after[f"intake_{k}"] - before[f"intake_{k}"]
                                             for k in ("urgent", "queued"))
        assert accounted == received            # each read payload counted once more (FAULTS.md)
        # nothing unvalidated applied: while a trajectory ran, y_d stayed on the accepted ones
        # (|target| <= 10 mm); a fault, if the starved real-time loop raised one, was a safe
        # stop (0 V from its first sample)
        s = client.samples()
        moving = [x for x in s if x.flags & F.TRAJECTORY_ACTIVE and not x.flags & F.FAULT]
        faulted = [x.cycle for x in s if x.flags & F.FAULT]
        active = sum(1 for x in s if x.flags & F.TRAJECTORY_ACTIVE)
        span = f"cycles {s[0].cycle}-{s[-1].cycle}" if s else "none"
        print(f"\nsamples {span}: {len(moving)} on a trajectory unfaulted, {len(faulted)} faulted; "
              f"faults after the flood {s1.faults!r}")
        # with what a failure needs to be traced (seen once before the twin and the daemon's
        # threads ran as deployed, above: random order seed 8, 411 missed answers in 2870 cycles)
        require(host_stalls, bool(moving),
                f"no trajectory ran unfaulted (first fault at cycle {min(faulted, default=None)}; "
                f"faults after the flood {s1.faults!r}; the flood began at t = {s0.t_s:.4f} s; "
                f"samples: {span}, {active} with a trajectory active)")
        assert max(abs(x.y_d_m) for x in moving) <= 0.0101
        assert all(x.u_v == 0.0 for x in s if x.flags & F.FAULT)
    finally:
        for close in reversed(made):
            close()
