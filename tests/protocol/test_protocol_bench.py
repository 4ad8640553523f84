"""bench.run returns percentiles per message type and the telemetry CPU share."""
import pytest

from arcdrive.clients.compose import bench_codecs as bench
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.payloads import CODECS


def test_run_reports_every_type_with_ordered_percentiles():
    r = bench.run(5)
    names = {c.cls.__name__ for c in CODECS.values()}
    assert set(r["encode_us"]) == names and set(r["decode_us"]) == names
    for table in (r["encode_us"], r["decode_us"]):
        for p in table.values():
            assert 0 < p["p50"] <= p["p99"]
    t1, t50 = r["telemetry"][1], r["telemetry"][50]
    assert (t1["messages_per_s"], t50["messages_per_s"]) == (2500.0, 50.0)
    # each figure times what it names: 50 samples cost more to encode than one, and batching
    # lowers the share of a core (8x in BENCHMARKS.md; 2x asked). The 5 % target itself is a
    # benchmark figure (BENCHMARKS.md), not asserted here.
    assert t50["encode_us"]["p50"] > 2.0 * t1["encode_us"]["p50"]
    assert t1["encode_cpu_percent"] > 2.0 * t50["encode_cpu_percent"]
    assert r["repeats"] == 5


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "3"])
def test_run_rejects_bad_repeats(bad):
    with pytest.raises(ConfigError, match="positive int"):
        bench.run(bad)
