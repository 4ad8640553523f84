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

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.clients.compose import realtime_settings
from arcdrive.clients.compose.bench_routed import operator_round
from arcdrive.clients.compose.shipped_deploy import ROUTER_UNIT as UNIT
from deploy_rig import Proc, router_json5, routed_xy, run_cli, unit_exec, unit_value
TRIALS = 10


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


def test_the_routed_xy_deployment_in_real_time_answers_stop_after_stop(tmp_path, port, certs):
    """Rounds as a new CLI call makes them (``bench_routed.operator_round``): a new session
    clears, enables and stops y, and Status shows the stop."""
    with routed_xy(tmp_path, port, certs) as d:
        opts = ZenohOptions.resolve(config_file=d.operator, env={}, connect_timeout_s=10.0)
        with DriveClient("x", opts, reply_timeout_s=2.0) as x, \
                DriveClient("y", opts, reply_timeout_s=2.0) as y:
            x.enable()
            before = y.status().stats
            lost = [r["why"] for r in (operator_round(y) for _ in range(TRIALS)) if r["why"]]
            after = y.status(5.0).stats if not lost else None
    assert not lost, f"{len(lost)} of {TRIALS} rounds unanswered or unapplied: {lost[:3]}"
    exchanges = after.cycles - before.cycles
    assert after.missed_feedback - before.missed_feedback < exchanges / 2, (before, after)
