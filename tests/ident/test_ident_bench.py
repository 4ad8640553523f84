"""The benchmark is pure and returns numbers; it also finds the two effects it plants. Its
speed target (10 s) is the benchmark's to report (`arcdrive bench`), not this test's: a timed
assertion here failed at load averages of 7-9 with the same CPU time."""
from __future__ import annotations

import pytest

from arcdrive.clients.compose import bench_analysis as bench

pytestmark = pytest.mark.slow


def test_bench_runs_and_reports_seconds():
    out = bench.run(repeats=1)
    assert out["samples"] == 150_000
    assert out["p50_s"] > 0 and out["min_s"] <= out["p50_s"] <= out["max_s"]
    assert out["effects_found"] == 2.0
