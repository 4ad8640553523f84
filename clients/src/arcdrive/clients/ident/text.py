"""The readable report ``arcdrive analyze`` prints without --json (and --report writes as Markdown)."""
from __future__ import annotations

from arcdrive.clients.units import unit_text

from .analysis import AnalysisResult


def _num(v: object) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def format_report(result: AnalysisResult, markdown: bool = False) -> str:
    d = result.to_dict()
    h = "## " if markdown else ""
    bullet = "- " if markdown else "  "
    units = d["base"]["units"]
    lines = [f"{'# ' if markdown else ''}Analysis of {result.prep.t_full.size} samples at {d['data']['sample_rate_hz']:.6g} Hz "
             f"(model: {d['model']}, decimation {d['data']['decimation']}, {d['data']['samples_used']} samples used, "
             f"last {result.spec.holdout_fraction:.0%} held out)"]
    lines += [f"{bullet}note: {n}" for n in d["data"]["notes"]] + [""]
    lines.append(f"{h}Base model")
    for name, value in d["base"]["parameters"].items():
        lines.append(f"{bullet}{name:<12} {value: .6g} {unit_text(units[name])}")
    lines.append(f"{bullet}residual rms {d['base']['residual_rms']:.4g} {result.spec.input_unit}, "
                 f"relative error {d['base']['relative_error']:.2%}")
    peaks = d["base_residual_peaks"]
    pos = ", ".join(f"{p['period_m'] * 1e3:.4g} mm ({p['amplitude']:.2g})" for p in peaks["position"][:3])
    tim = ", ".join(f"{p['frequency_hz']:.4g} Hz ({p['amplitude']:.2g})" for p in peaks["time"][:3])
    lines += [f"{bullet}residual peaks against position: {pos}", f"{bullet}residual peaks against time: {tim}", ""]
    lines.append(f"{h}Effects found")
    if not d["effects"]:
        lines.append(f"{bullet}no significant unmodelled effect")
    for e in d["effects"]:
        params = ", ".join(f"{k} = {_num(v)}" for k, v in e["params"].items() if k not in ("sin", "cos"))
        lines.append(f"{bullet}{e['kind']}: {params}")
        lines.append(f"{bullet}  explains {e['explained_fraction']:.1%} of the base residual energy, p = {e['p_value']:.2g}, "
                     f"held-out rms -{e['holdout_gain']:.1%}")
    lines += ["", f"{h}Before and after"]
    ho = d["holdout"]
    lines.append(f"{bullet}whole record: relative error {d['base']['relative_error']:.2%} -> {d['final']['relative_error']:.2%}, "
                 f"rms {d['base']['residual_rms']:.4g} -> {d['final']['residual_rms']:.4g}")
    lines.append(f"{bullet}fitting part: relative error {ho['base_fit_relative_error']:.2%} -> {ho['final_fit_relative_error']:.2%}, "
                 f"rms {ho['base_fit_residual_rms']:.4g} -> {ho['final_fit_residual_rms']:.4g}")
    lines.append(f"{bullet}held-out part: relative error {ho['base_relative_error']:.2%} -> {ho['final_relative_error']:.2%}, "
                 f"rms {ho['base_residual_rms']:.4g} -> {ho['final_residual_rms']:.4g}")
    return "\n".join(lines) + "\n"
