"""``bench_routed``: the router's two settings come from the shipped unit, and the verdict
holds the shipped setting alone to its target (every round answered and applied, at most 1 %
of y's exchanges missed), counting a Status that went unanswered as a miss."""
from __future__ import annotations

from pathlib import Path

from arcdrive.clients.compose import bench_routed
from arcdrive.clients.compose.realtime_settings import ROUTER_FIFO_PRIORITY


def _row(router="shipped", rounds=500, failed=0, exchanges=6250, missed=0) -> dict:
    return {"router": router, "rounds": rounds, "failed": failed, "enable_refused": 0,
            "why": [], "estop_answer_ms": [5.0, 12.0], "round_ms": [35.0, 45.0],
            "exchanges": exchanges, "missed": missed, "overruns": 9,
            "faults": {"EMERGENCY_STOP": 50}, "log_held_back": 400}


def test_the_settings_are_bare_and_the_units_own():
    s = bench_routed.router_settings(Path("/tmp/r.json5"))
    assert s["SCHED_OTHER"] == ["--config", "/tmp/r.json5"]
    assert s["shipped"] == ["--config", "/tmp/r.json5", "--fifo-priority", str(ROUTER_FIFO_PRIORITY)]


def test_the_shipped_router_must_answer_every_round_and_miss_at_most_one_percent():
    assert bench_routed.met(_row())
    assert bench_routed.met(_row(missed=62))                  # 0.99 %
    assert not bench_routed.met(_row(missed=63))              # 1.01 %
    assert not bench_routed.met(_row(failed=1))
    assert not bench_routed.met(_row(rounds=0))
    assert not bench_routed.met(_row(exchanges=None, missed=None))   # Status unanswered
    assert bench_routed.met(_row("SCHED_OTHER", failed=1, exchanges=None, missed=None))


def test_the_table_says_what_failed_and_the_verdict():
    bad = _row("SCHED_OTHER", rounds=1, failed=1, exchanges=None, missed=None)
    bad["why"] = ["axis y not held by its twin within 30 s"]
    text = bench_routed.format_rows([bad, _row(), _row(missed=100)])
    assert "axis y not held by its twin within 30 s" in text
    assert "6250" in text and "400 log lines held back" in text
    assert text.splitlines()[-1].endswith("in 1 of 2 runs: missed")
