"""`arcdrive bench --markdown` prints BENCHMARKS.md's rows from the figures: each number, ratio
and verdict is checked against a hand-made set of figures."""
from arcdrive.clients.cli import main
from arcdrive.clients.compose.bench_markdown import codec_rows, law_rows, result_rows, telemetry_rows

FIGURES = {
    "machine": {"python": "3.11.7", "processor": "Xeon", "cpus": 2},
    "controller_step": {
        "baseline_P": {"p50_us": 0.2, "p99_us": 0.5, "mean_us": 0.3},
        "PID": {"p50_us": 1.4, "p99_us": 2.0, "mean_us": 1.5},
        "DCARC1": {"p50_us": 7.0, "p99_us": 12.0, "mean_us": 7.5},
        "DCARC2": {"p50_us": 8.0, "p99_us": 26.0, "mean_us": 8.5},
    },
    "twin": {"twin": {"p50_us": 5.0, "p99_us": 9.0}, "baseline_euler_mass": {"p50_us": 0.125},
             "real_time_factor_p50": 80.0, "real_time_factor_mean": 40.0, "cost_ratio_to_baseline_p50": 40.0},
    "protocol": {"encode_us": {"Status": {"p50": 8.5, "p99": 12.0}},
                 "decode_us": {"Status": {"p50": 11.75, "p99": 16.5}}},
    "analysis": {"samples": 150000.0, "repeats": 3.0, "p50_s": 1.5, "min_s": 1.0, "max_s": 11.0},
    "monitor_sink": {"samples": 5000, "repeats": 3, "samples_per_s_p50": 4000.0,
                     "baseline_columns_per_s_p50": 2000000.0, "cost_ratio_to_baseline": 500.0,
                     "target_samples_per_s": 5000.0},
    "replay": {"samples": 24841, "repeats": 3, "replay_p50_s": 4.5, "replay_max_s": 4.8,
               "load_csv_s": 0.75, "baseline_euler_loop_p50_s": 0.02, "ratio_to_baseline": 225.0,
               "target_s": 5.0},
}


def test_law_rows_carry_ratio_and_verdict_per_law():
    rows = law_rows(FIGURES)
    assert rows[2] == "| PID step | 1.40 µs | 2.00 µs | 0.20 µs | 7.0× | – | – |"
    assert rows[3] == "| DCARC1 step | 7.00 µs | 12.00 µs | 0.20 µs | 35.0× | p99 ≤ 25 µs | **met** |"
    assert rows[4] == "| DCARC2 step | 8.00 µs | 26.00 µs | 0.20 µs | 40.0× | p99 ≤ 25 µs | **not met** |"
    # the real-time factor's verdict is on the mean (400 µs / 10 µs = 40 < 50)
    assert rows[5] == ("| twin sample | 5.00 µs | 9.00 µs | 0.12 µs | 40× | real-time factor ≥ 50 | "
                       "**not met** (80 p50, 40 mean) |")


def test_codec_and_result_rows():
    assert codec_rows(FIGURES["protocol"])[2] == "| Status | 8.50 / 12.00 | 11.75 / 16.50 |"
    telemetry = {1: {"messages_per_s": 2500.0, "encode_cpu_percent": 1.8, "encode_cpu_percent_p99": 3.0,
                     "decode_cpu_percent": 1.9},
                 50: {"messages_per_s": 50.0, "encode_cpu_percent": 3.0, "encode_cpu_percent_p99": 4.0,
                      "decode_cpu_percent": 2.5}}
    t = telemetry_rows({"telemetry": telemetry})
    assert t[2] == "| N = 1 (baseline) | 2,500 | 1.80 % (3.00 %) | 1.90 % | – | – |"
    # encode and decode together take 5.5 % of a core: over the target
    assert t[3] == "| N = 50 (default) | 50 | 3.00 % (4.00 %) | 2.50 % | under 5 % | **not met** |"
    rows = result_rows(FIGURES)
    assert rows[2] == ("| analysis of 150000 samples, 3 repeats | p50 1.50 s (min 1.00, max 11.00) | – | – | "
                       "≤ 10 s | **met** |")
    assert rows[3] == ("| monitor sink, 5000 samples, 3 repeats | p50 4,000 samples/s | 2,000,000/s | 500× | "
                       "≥ 5,000/s | **not met** |")
    # replay's target includes the CSV load: 4.5 + 0.75 > 5
    assert rows[4] == ("| replay of 24841 samples, 3 repeats | p50 4.50 s (max 4.80) | 0.020 s | 225.0× | "
                       "≤ 5 s | **not met** |")


def test_json_and_markdown_together_are_refused(capsys):
    assert main(["bench", "--json", "--markdown"]) == 2
    assert "give one of them" in capsys.readouterr().err
