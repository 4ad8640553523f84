"""Plain-text form of the bench figures."""
from __future__ import annotations

TARGET_DCARC_P99_US = 25.0
TARGET_TWIN_RTF = 50.0
TARGET_ANALYSIS_S = 10.0


def format_bench(f: dict) -> str:
    m = f["machine"]
    lines = [f"machine: python {m['python']}, {m['processor']}, {m['cpus']} cpus", "",
             "controller step (one law step, in a closed loop on the twin)",
             f"{'law':<12}{'p50 us':>9}{'p99 us':>9}{'mean us':>9}{'p50/baseline':>14}"]
    for law, r in f["controller_step"].items():
        ratio = r.get("p50_ratio_to_baseline")
        lines.append(f"{law:<12}{r['p50_us']:>9.2f}{r['p99_us']:>9.2f}{r['mean_us']:>9.2f}"
                     f"{(f'{ratio:.1f}x' if ratio else '-'):>14}")
    for law in ("DCARC1", "DCARC2"):
        p99 = f["controller_step"][law]["p99_us"]
        lines.append(f"  {law} p99 {p99:.1f} us vs target <= {TARGET_DCARC_P99_US:.0f} us: "
                     f"{'met' if p99 <= TARGET_DCARC_P99_US else 'MISSED'}")
    t = f["twin"]
    lines += ["", "twin (one 0.4 ms sample)",
              f"  twin step p50 {t['twin']['p50_us']:.2f} us, p99 {t['twin']['p99_us']:.2f} us; "
              f"baseline Euler mass p50 {t['baseline_euler_mass']['p50_us']:.2f} us "
              f"(twin costs {t['cost_ratio_to_baseline_p50']:.1f}x)",
              f"  real-time factor {t['real_time_factor_p50']:.0f} (p50), {t['real_time_factor_mean']:.0f} (mean) "
              f"vs target >= {TARGET_TWIN_RTF:.0f}: "
              f"{'met' if t['real_time_factor_mean'] >= TARGET_TWIN_RTF else 'MISSED'}"]
    if "protocol" in f:
        lines += ["", "protocol codecs (per message)"] + _codec_table(f["protocol"])
    if "analysis" in f:
        a = f["analysis"]
        lines += ["", f"analysis of a 60 s recording at 2.5 kHz ({a['samples']:.0f} samples): p50 {a['p50_s']:.2f} s, "
                  f"min {a['min_s']:.2f} s, max {a['max_s']:.2f} s over {a['repeats']:.0f} runs, "
                  f"{a['effects_found']:.0f} planted effects found; target <= {TARGET_ANALYSIS_S:.0f} s: "
                  f"{'met' if a['p50_s'] <= TARGET_ANALYSIS_S else 'MISSED'}"]
    if "monitor_sink" in f:
        r = f["monitor_sink"]
        lines += ["", f"rerun monitor sink ({r['samples']} samples in 50-sample batches, θ̂ every other "
                  f"batch, into an .rrd): p50 {r['samples_per_s_p50']:.0f} samples/s over {r['repeats']} runs; "
                  f"baseline, the same batches as numpy columns only: {r['baseline_columns_per_s_p50']:.0f}/s "
                  f"(the sink costs {r['cost_ratio_to_baseline']:.1f}x); target >= "
                  f"{r['target_samples_per_s']:.0f}/s (2 x the loop's 2.5 kHz): "
                  f"{'met' if r['samples_per_s_p50'] >= r['target_samples_per_s'] else 'MISSED'}"]
    if "replay" in f:
        r = f["replay"]
        lines += ["", f"replay of the EMPS estimation run ({r['samples']} samples, {r['duration_s']:.1f} s; twin and "
                  f"rigid base under the rig's loop): p50 {r['replay_p50_s']:.2f} s, max {r['replay_max_s']:.2f} s over "
                  f"{r['repeats']} runs (twin alone {r['twin_run_p50_s']:.2f} s, CSV load {r['load_csv_s']:.2f} s); "
                  f"baseline, the loop on an Euler mass: {r['baseline_euler_loop_p50_s']:.3f} s "
                  f"(replay costs {r['ratio_to_baseline']:.1f}x); target <= {r['target_s']:.0f} s: "
                  f"{'met' if r['replay_p50_s'] + r['load_csv_s'] <= r['target_s'] else 'MISSED'}"]
    lines += ["", "longer runs: make bench-loop (real-time loop over zenoh and CAN, 60 s each), "
              "make bench-tls, make soak DURATION=120"]
    return "\n".join(lines)


def _codec_table(codec: dict) -> list[str]:
    enc, dec = codec.get("encode_us", {}), codec.get("decode_us", {})
    lines = [f"  {'message':<16}{'enc p50':>9}{'enc p99':>9}{'dec p50':>9}{'dec p99':>9}  (us)"]
    for name in enc:
        e, d = enc[name], dec.get(name, {})
        lines.append(f"  {name:<16}{e['p50']:>9.2f}{e['p99']:>9.2f}{d.get('p50', float('nan')):>9.2f}"
                     f"{d.get('p99', float('nan')):>9.2f}")
    for n, t in codec.get("telemetry", {}).items():
        lines.append(f"  telemetry N={n}: {t['messages_per_s']:.0f} msg/s, {t['bytes']} B, encode "
                     f"{t['encode_cpu_percent']:.2f} % of a core (p99 {t['encode_cpu_percent_p99']:.2f} %), "
                     f"decode {t['decode_cpu_percent']:.2f} %")
    rest = {k: v for k, v in codec.items() if k not in ("encode_us", "decode_us", "telemetry")}
    if rest:
        lines.append(_indent(rest))
    return lines


def _indent(obj, depth: int = 1) -> str:
    pad = "  " * depth
    if isinstance(obj, dict):
        out = []
        for k, v in obj.items():
            if isinstance(v, dict):
                out.append(f"{pad}{k}:")
                out.append(_indent(v, depth + 1))
            else:
                out.append(f"{pad}{k}: {v:.3g}" if isinstance(v, float) else f"{pad}{k}: {v}")
        return "\n".join(out)
    return f"{pad}{obj}"
