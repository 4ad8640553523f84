"""The rows of BENCHMARKS.md's ``make bench`` tables, from the figures of ``arcdrive bench``.

``arcdrive bench --markdown`` prints them, so the recorded table is pasted from a run, not
retyped. The targets are bench_report's, declared once there.
"""
from __future__ import annotations

from arcdrive.protocol.limits import TELEMETRY_N_DEFAULT

from arcdrive.clients.compose.bench_report import TARGET_ANALYSIS_S, TARGET_DCARC_P99_US, TARGET_TWIN_RTF

LAW_HEADER = ("| figure | p50 | p99 | baseline p50 | ratio | target | met |",
              "|---|---|---|---|---|---|---|")
CODEC_HEADER = ("| message | encode p50 / p99 µs | decode p50 / p99 µs |",
                "|---|---|---|")
TELEMETRY_HEADER = ("| telemetry at 2.5 kHz, share of one core | messages/s | encode (p99) | decode | target | met |",
                    "|---|---|---|---|---|---|")
TARGET_TELEMETRY_CPU_PERCENT = 5.0
RESULT_HEADER = ("| figure | result | baseline (same run) | ratio | target | met |",
                 "|---|---|---|---|---|---|")


def _met(ok: bool) -> str:
    return "**met**" if ok else "**not met**"


def law_rows(f: dict) -> list[str]:
    """One row per law and one for the twin, in BENCHMARKS.md's columns."""
    steps, base = f["controller_step"], f["controller_step"]["baseline_P"]["p50_us"]
    rows = [*LAW_HEADER]
    for law in ("PID", "DCARC1", "DCARC2"):
        s = steps[law]
        target = "–" if law == "PID" else f"p99 ≤ {TARGET_DCARC_P99_US:g} µs"
        met = "–" if law == "PID" else _met(s["p99_us"] <= TARGET_DCARC_P99_US)
        rows.append(f"| {law} step | {s['p50_us']:.2f} µs | {s['p99_us']:.2f} µs | {base:.2f} µs | "
                    f"{s['p50_us'] / base:.1f}× | {target} | {met} |")
    t = f["twin"]
    rtf = t["real_time_factor_mean"]
    rows.append(f"| twin sample | {t['twin']['p50_us']:.2f} µs | {t['twin']['p99_us']:.2f} µs | "
                f"{t['baseline_euler_mass']['p50_us']:.2f} µs | {t['cost_ratio_to_baseline_p50']:.0f}× | "
                f"real-time factor ≥ {TARGET_TWIN_RTF:g} | {_met(rtf >= TARGET_TWIN_RTF)} "
                f"({t['real_time_factor_p50']:.0f} p50, {rtf:.0f} mean) |")
    return rows


def codec_rows(codec: dict) -> list[str]:
    rows = [*CODEC_HEADER]
    for name, e in codec["encode_us"].items():
        d = codec["decode_us"][name]
        rows.append(f"| {name} | {e['p50']:.2f} / {e['p99']:.2f} | {d['p50']:.2f} / {d['p99']:.2f} |")
    return rows


def telemetry_rows(codec: dict) -> list[str]:
    """N = 1 is the baseline; the default batch carries the target."""
    rows = [*TELEMETRY_HEADER]
    for n, t in codec["telemetry"].items():
        baseline, default = int(n) == 1, int(n) == TELEMETRY_N_DEFAULT
        name = f"N = {n}" + (" (baseline)" if baseline else " (default)" if default else "")
        target = f"under {TARGET_TELEMETRY_CPU_PERCENT:g} %" if default else "–"
        met = _met(t["encode_cpu_percent"] + t["decode_cpu_percent"] < TARGET_TELEMETRY_CPU_PERCENT) if default else "–"
        rows.append(f"| {name} | {t['messages_per_s']:,.0f} | {t['encode_cpu_percent']:.2f} % "
                    f"({t['encode_cpu_percent_p99']:.2f} %) | {t['decode_cpu_percent']:.2f} % | {target} | {met} |")
    return rows


def result_rows(f: dict) -> list[str]:
    """Analysis, monitor sink and replay, each beside its baseline where it has one."""
    rows = [*RESULT_HEADER]
    if "analysis" in f:
        a = f["analysis"]
        rows.append(f"| analysis of {a['samples']:.0f} samples, {a['repeats']:.0f} repeats | p50 {a['p50_s']:.2f} s "
                    f"(min {a['min_s']:.2f}, max {a['max_s']:.2f}) | – | – | ≤ {TARGET_ANALYSIS_S:g} s | "
                    f"{_met(a['p50_s'] <= TARGET_ANALYSIS_S)} |")
    if "monitor_sink" in f:
        r = f["monitor_sink"]
        rows.append(f"| monitor sink, {r['samples']} samples, {r['repeats']} repeats | "
                    f"p50 {r['samples_per_s_p50']:,.0f} samples/s | {r['baseline_columns_per_s_p50']:,.0f}/s | "
                    f"{r['cost_ratio_to_baseline']:.0f}× | ≥ {r['target_samples_per_s']:,.0f}/s | "
                    f"{_met(r['samples_per_s_p50'] >= r['target_samples_per_s'])} |")
    if "replay" in f:
        r = f["replay"]
        rows.append(f"| replay of {r['samples']} samples, {r['repeats']} repeats | p50 {r['replay_p50_s']:.2f} s "
                    f"(max {r['replay_max_s']:.2f}) | {r['baseline_euler_loop_p50_s']:.3f} s | "
                    f"{r['ratio_to_baseline']:.1f}× | ≤ {r['target_s']:g} s | "
                    f"{_met(r['replay_p50_s'] + r['load_csv_s'] <= r['target_s'])} |")
    return rows


def format_markdown(f: dict) -> str:
    m = f["machine"]
    parts = [f"python {m['python']}, {m['processor']}, {m['cpus']} cpus", "", *law_rows(f)]
    if "protocol" in f:
        parts += ["", *codec_rows(f["protocol"]), "", *telemetry_rows(f["protocol"])]
    parts += ["", *result_rows(f)]
    return "\n".join(parts)
