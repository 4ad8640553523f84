"""Daemon loop + zenoh + twin node (a subprocess), on loopback with scouting off."""
from __future__ import annotations

import signal

import numpy as np
import pytest

from arcdrive.clients.compose.simulate import run_closed_loop
from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import DriveState, EventKind, Fault, QueryTopic, Reason
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.config import load_config
from arcdrive.service.daemon.app import Daemon
from arcdrive.service.law import Controller, make_law
from arcdrive.clients.compose.metrics import indices
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage

from helpers import Client, accepted, start_twin
from netports import free_port

DURATION_S = 4.0
T = 0.4e-3


def daemon_config(port, **loop):
    return load_config({"loop": {"clock": "lockstep", **loop},
                        "zenoh": {"listen": [f"tcp/127.0.0.1:{port}"]},
                        "stream": {"queue_size": 100000},
                        "axes": {"x": {"drive": {"backend": "zenoh"}}}})


@pytest.fixture
def rig_port():
    return free_port()


@pytest.fixture
def rig(tmp_path, request, rig_port):
    """Daemon (this process) listening on ``rig_port``, twin subprocess and client connecting."""
    # the lockstep timeout: the comparison with the in-process run waits long, so that a late
    # answer under CI load is not a missed (extrapolated) cycle; the fault tests need it short
    port, timeout_s = rig_port, getattr(request, "param", 0.02)
    made = []
    try:
        d = Daemon(daemon_config(port, lockstep_timeout_s=timeout_s)).start()
        made.append(d.stop)
        twin = start_twin(tmp_path, port)
        made.append(twin.kill)
        client = Client(port)
        made.append(client.close)
        yield d, twin, client
    finally:
        for close in reversed(made):
            close()


@pytest.mark.slow
@pytest.mark.parametrize("rig", [0.5], indirect=True)
def test_lockstep_sinusoid_over_zenoh_matches_the_in_process_run(rig):
    d, twin, client = rig
    assert client.wait_for(accepted(client.send(m.Enable())), 10)
    n = round(DURATION_S / T)
    client.send(m.Sinusoid(0.05, 4.0, 0.0, DURATION_S))

    def finished(got):
        s = [x for t in got["telemetry"] for x in t.samples]
        active = [x for x in s if x.flags & F.TRAJECTORY_ACTIVE]
        return len(active) >= n and s[-1].cycle > active[-1].cycle

    assert client.wait_for(finished, 180), "the sinusoid did not finish"   # lockstep: time is the host's
    run = [x for x in client.samples() if x.flags & F.TRAJECTORY_ACTIVE][:n]
    got = indices(np.array([x.t_s for x in run]) - run[0].t_s, np.array([x.e_m for x in run]),
                  np.array([x.u_v for x in run])).as_dict()
    ref = run_closed_loop(Controller(make_law("DCARC1")), Stage(),
                          Sine(duration_s=DURATION_S)).indices().as_dict()
    # u travels in whole µV, so the position leaves the in-process run's by one count after
    # about 430 samples (README): seen e_M equal, the others at most 1.0e-3 apart (L2[Δu]);
    # held at 3e-3, three times that
    for key in ("e_M_um", "e_F_um", "L2e_um", "L2u_V", "L2du_V", "c_u"):
        assert got[key] == pytest.approx(ref[key], rel=3e-3), key
    print("\nzenoh lockstep vs in-process:", {k: (round(got[k], 5), round(ref[k], 5))
                                               for k in got if got[k] is not None})
    # lockstep: every cycle is there, batched by N = 50, in order
    cycles = [x.cycle for x in client.samples()]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert all(len(t.samples) == 50 for t in client.got["telemetry"][:-1])
    est_t = [e.t_s for e in client.got["estimates"]]
    assert est_t and max(np.diff(est_t)) <= 0.01 + 1e-9                  # ≥ 100 Hz
    status_t = [s.t_s for s in client.got["status"]]
    assert np.diff(status_t).max() == pytest.approx(0.1, abs=1e-9)       # 10 Hz, loop time
    # the queryable: typed replies, typed errors
    [status] = client.query(codec.encode(m.Query(QueryTopic.STATUS)))
    assert isinstance(status, m.Status) and status.state is DriveState.OPERATION_ENABLED
    [config] = client.query(codec.encode(m.Query(QueryTopic.CONFIG)))
    entries = {e.key: e.value for e in config.entries}
    assert entries["loop.period_s"] == T and entries["safety.watchdog_s"] == 0.05
    [error] = client.query(b"\x00\x01")
    assert isinstance(error, m.ErrorReply) and error.reason is Reason.MALFORMED


@pytest.mark.slow
def test_killing_the_twin_faults_at_the_watchdog_time_until_cleared(rig, rig_port, tmp_path):
    d, twin, client = rig
    assert client.wait_for(accepted(client.send(m.Enable())), 10)
    client.send(m.Sinusoid(0.02, 4.0, 0.0, 30.0))
    assert client.wait_for(lambda g: any(x.flags & F.TRAJECTORY_ACTIVE
                                         for t in g["telemetry"][-1:] for x in t.samples), 20)
    before_kill = client.samples()[-1].cycle                # every row so far predates the kill
    twin.kill()                                             # SIGKILL: no goodbye
    faulted = lambda g: any(e.kind is EventKind.FAULT_RAISED for e in g["events"])
    assert client.wait_for(faulted, 10)
    [fault] = [e for e in client.got["events"] if e.kind is EventKind.FAULT_RAISED]
    assert fault.faults == Fault.FEEDBACK_WATCHDOG
    assert client.wait_for(lambda g: any(x.flags & F.FAULT for t in g["telemetry"]
                                         for x in t.samples), 10)
    s = client.samples()
    # the silence the kill began (a late frame under load before it would be a stale row too)
    first_stale = next(x.cycle for x in s if x.cycle > before_kill and x.flags & F.FEEDBACK_STALE)
    first_fault = next(x.cycle for x in s if x.flags & F.FAULT)
    # silence reaches safety.watchdog_s (50 ms = 125 cycles) at the 125th cycle after the last
    # fresh feedback, which is the 124th after the first stale one
    assert first_fault - first_stale == round(0.05 / T) - 1
    assert all(x.u_v == 0.0 for x in s if x.cycle >= first_fault)
    # stays faulted: a new Enable is refused while the fault is active
    seq = client.send(m.Enable())
    assert client.wait_for(lambda g: any(e.command_seq == seq and e.reason is Reason.FAULT_ACTIVE
                                         for e in g["events"]), 10)
    assert d.core("x").state is DriveState.FAULT
    # a new twin, then ClearFault: disabled, not moving
    twin2 = start_twin(tmp_path, rig_port, name="twin2")
    try:
        # clear only once the new twin answers (its feedback reaches the daemon again)
        n_before = len(client.samples())
        assert client.wait_for(lambda g: any(not x.flags & F.FEEDBACK_STALE
                                             for x in client.samples()[n_before:]), 20)
        assert client.wait_for(accepted(client.send(m.ClearFault())), 10)
        assert client.wait_for(lambda g: g["status"] and g["status"][-1].state
                               is DriveState.SWITCH_ON_DISABLED and not g["status"][-1].faults, 10)
        assert d.core("x").target is DriveState.SWITCH_ON_DISABLED
    finally:
        twin2.signal(signal.SIGTERM)
        assert twin2.finish(10) == 0
