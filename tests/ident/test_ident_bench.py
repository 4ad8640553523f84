"""The benchmark is pure and returns numbers; it also finds the two effects it plants."""
from __future__ import annotations

import pytest

from arcdrive.clients.ident import bench

pytestmark = pytest.mark.slow


def test_bench_runs_and_reports_seconds():
    out = bench.run(repeats=1)
    assert out["samples"] == 150_000
    assert 0 < out["p50_s"] < 10.0
    assert out["effects_found"] == 2.0
