"""`arcdrive bench --json` runs every figure and reports each beside its baseline (no timing
asserted here: the figures are for BENCHMARKS.md, not a pass/fail)."""
import json

from arcdrive.clients.cli import main


def test_bench_json_has_every_figure_and_its_baseline(capsys):
    assert main(["bench", "--quick", "--json"]) == 0
    f = json.loads(capsys.readouterr().out)
    steps = f["controller_step"]
    assert set(steps) == {"baseline_P", "PID", "DCARC1", "DCARC2"}
    for law in ("PID", "DCARC1", "DCARC2"):
        s = steps[law]
        assert 0 < s["p50_us"] <= s["p99_us"]
        assert s["p50_ratio_to_baseline"] == s["p50_us"] / steps["baseline_P"]["p50_us"]
    twin = f["twin"]
    assert twin["real_time_factor_p50"] == 400.0 / twin["twin"]["p50_us"]
    assert "Telemetry" in f["protocol"]["encode_us"] and f["analysis"]["effects_found"] == 2
