"""`arcdrive bench --json` runs every figure and reports each beside its baseline (no speed
target asserted here: the figures are for BENCHMARKS.md, not a pass/fail). What is checked is
that each figure times what it names: a law step costs more than the one-multiply baseline
(34x for DCARC, 7x for PID in BENCHMARKS.md; 2x asked here), the twin more than a frictionless
Euler step (41x; 2x asked)."""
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
        assert s["p50_ratio_to_baseline"] > 2.0, (law, s)
    assert steps["DCARC1"]["p50_us"] > steps["PID"]["p50_us"]      # 10 parameters adapted vs none
    twin = f["twin"]
    assert twin["twin"]["p50_us"] > 2.0 * twin["baseline_euler_mass"]["p50_us"], twin
    assert "Telemetry" in f["protocol"]["encode_us"] and f["analysis"]["effects_found"] == 2
    sink = f["monitor_sink"]                 # the monitor's rerun sink beside numpy columns
    assert sink["samples"] == 5000 and sink["cost_ratio_to_baseline"] > 2.0, sink
