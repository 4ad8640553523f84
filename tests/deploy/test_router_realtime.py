"""The router as the shipped unit runs it (deploy/arcdrive-router.service): its threads at
SCHED_FIFO, at the twins' priority, and the routed X-Y deployment, in real time as shipped,
answering an operator who stops and re-enables an axis again and again.

On SCHED_OTHER, beside the real-time daemon (its loop at 50, its other threads at 10) and two
real-time twins (20) on two cores, the router that carries every exchange got only the CPU
they left: after the first EmergencyStop both axes' feedback came late, every exchange was
missed and commands went unanswered (BENCHMARKS.md, "Routed deployment").
"""
from __future__ import annotations

import os
import secrets
import time
from pathlib import Path

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.clients.compose import realtime_settings
from arcdrive.protocol.enums import DriveState, Fault
from arcdrive.protocol.errors import ArcdriveError, CommandRejected
from arcdrive.protocol.messages import EmergencyStop
from deploy_rig import Proc, router_json5, run_cli, shipped, unit_exec, unit_value, until

UNIT = "arcdrive-router.service"
TRIALS = 10


def _unit_args(config: Path) -> list[str]:
    """The unit's ``arcdrive`` arguments, with this host's config file."""
    args = unit_exec(UNIT)[1:]                     # after "router"
    args[args.index("--config") + 1] = str(config)
    return args


def test_the_unit_runs_the_router_at_the_twins_priority_and_permits_it():
    args = unit_exec(UNIT)
    assert args[0] == "router"
    priority = int(args[args.index("--fifo-priority") + 1])
    assert priority == realtime_settings.ROUTER_FIFO_PRIORITY == realtime_settings.TWIN_FIFO_PRIORITY
    assert int(unit_value(UNIT, "LimitRTPRIO")) >= priority


def test_every_thread_of_the_router_runs_at_its_fifo_priority(tmp_path, port):
    cfg = router_json5(tmp_path / "router.json5", [f"tcp/127.0.0.1:{port}"])
    with Proc("router", "--config", str(cfg), "--fifo-priority", "20") as r:
        line = r.wait_line('"msg": "router ready"', 30)
        if '"fifo_priority": 20' not in line:        # a machine that refuses SCHED_FIFO
            assert '"fifo_priority": null' in line, line
            assert any("SCHED_FIFO priority 20 refused" in x for x in r.lines), r.lines[-5:]
            return
        tids = os.listdir(f"/proc/{r.proc.pid}/task")
        assert len(tids) > 3                          # zenoh's runtime threads among them
        for tid in map(int, tids):
            assert os.sched_getscheduler(tid) == os.SCHED_FIFO, tid
            assert os.sched_getparam(tid).sched_priority == 20, tid


def test_a_priority_out_of_range_is_refused_with_what_is_accepted(tmp_path, port):
    cfg = router_json5(tmp_path / "router.json5", [f"tcp/127.0.0.1:{port}"])
    out = run_cli("router", "--config", str(cfg), "--fifo-priority", "0", timeout_s=60)
    assert out.returncode == 2, out.stderr
    assert "--fifo-priority 0: SCHED_FIFO priorities are 1 to 99" in out.stderr


def _stop_and_enable(y: DriveClient) -> str | None:
    """One operator's round, as a new CLI call makes it: a new session clears, enables and
    stops y; what went unanswered or unapplied (None: nothing)."""
    y.session_id, y.daemon_id = secrets.randbits(64) | 1, None
    try:
        y.clear_fault()
        try:
            y.enable()                 # refused if a fault came meanwhile: answered, not lost
        except CommandRejected as err:
            if err.reason != "FAULT_ACTIVE":
                raise
        time.sleep(0.02)
        y.command(EmergencyStop())
        return None if y.status().faults & Fault.EMERGENCY_STOP else "no EMERGENCY_STOP after it"
    except ArcdriveError as err:
        return str(err)[:160]


def test_the_routed_xy_deployment_in_real_time_answers_stop_after_stop(tmp_path, port, certs):
    ids = {who: shipped(f"zenoh/{who}.json5", tmp_path, port, certs)
           for who in ("daemon", "twin-x", "twin-y", "operator", "viewer")}
    router = shipped("router.json5", tmp_path, port, certs)
    daemon = shipped("axis-xy.toml", tmp_path, port, certs, realtime=True)
    twins = [shipped(n, tmp_path, port, certs, realtime=True)
             for n in ("twin-x-routed.toml", "twin-y.toml")]
    opts = ZenohOptions.resolve(config_file=ids["operator"], env={}, connect_timeout_s=10.0)
    with Proc("router", *_unit_args(router)) as r:
        r.wait_line('"msg": "router ready"', 30)
        with Proc("serve", "--config", str(daemon)) as serve, \
                Proc("twin", "--config", str(twins[0])) as tx, \
                Proc("twin", "--config", str(twins[1])) as ty:
            serve.wait_line('"msg": "ready"', 30)
            tx.wait_line("twin x ready", 30)
            ty.wait_line("twin y ready", 30)
            with DriveClient("x", opts, reply_timeout_s=2.0) as x, \
                    DriveClient("y", opts, reply_timeout_s=2.0) as y:
                for c in (x, y):
                    assert until(lambda c=c: c.status(2.0).state is DriveState.SWITCH_ON_DISABLED,
                                 20), f"axis {c.axis} not held by its twin"
                x.enable()
                before = y.status().stats
                lost = [why for why in (_stop_and_enable(y) for _ in range(TRIALS)) if why]
                after = y.status(5.0).stats if not lost else None
    assert not lost, f"{len(lost)} of {TRIALS} rounds unanswered or unapplied: {lost[:3]}"
    exchanges = after.cycles - before.cycles
    assert after.missed_feedback - before.missed_feedback < exchanges / 2, (before, after)
