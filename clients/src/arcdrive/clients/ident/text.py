"""The readable report ``arcdrive analyze`` prints without --json (and --report writes as Markdown)."""
from __future__ import annotations

from arcdrive.clients.units import unit_text

from .result import AnalysisResult


def _num(v: object) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def _long(v: object) -> bool:
    """A list too long for a line (it is in --json)."""
    return isinstance(v, list) and len(v) > 9


def _step(q_m: float) -> str:
    return f"{q_m * 1e6:.3g} µm" if q_m > 0 else "none: positions on no grid"


def _verdict(result: AnalysisResult) -> str:
    """The first line's verdict: complete, or the share of the residual still unexplained."""
    fl = result.floor
    if result.complete:
        return "the model explains all but the floor"
    return (f"{fl.unexplained(result.final.residual_rms):.0%} of the residual energy is unexplained "
            f"by the model ({'even with' if result.effects else 'no'} effects found)")


def format_report(result: AnalysisResult, markdown: bool = False) -> str:
    d = result.to_dict()
    h = "## " if markdown else ""
    bullet = "- " if markdown else "  "
    more = "  " if markdown else "    "        # a line that continues the bullet above it
    units = d["base"]["units"]
    unit = result.spec.input_unit
    lines = [f"{'# ' if markdown else ''}Analysis of {result.prep.t_full.size} samples at {d['data']['sample_rate_hz']:.6g} Hz "
             f"(model: {d['model']}, decimation {d['data']['decimation']}, {d['data']['samples_used']} samples used, "
             f"last {result.spec.holdout_fraction:.0%} held out)"]
    fl = result.floor
    lines.append(f"{bullet}residual at {fl.ratio(result.final.residual_rms):.3g} × its floor "
                 f"(base fit {fl.ratio(result.base.residual_rms):.3g} ×): {_verdict(result)}")
    lines.append(f"{bullet}floor {fl.rms:.3g} {unit}: quantization {fl.quantization_rms:.3g} "
                 f"(encoder step {_step(fl.quantum_m)}), noise above {fl.band_hz[0]:.3g} Hz {fl.noise_rms:.3g}, "
                 f"input resolution {fl.resolution_rms:.3g}")
    lines += [f"{bullet}note: {n}" for n in d["data"]["notes"]] + [""]
    lines.append(f"{h}Base model")
    for name, value in d["base"]["parameters"].items():
        lines.append(f"{bullet}{name:<12} {value: .6g} {unit_text(units[name])}")
    lines.append(f"{bullet}residual rms {d['base']['residual_rms']:.4g} {result.spec.input_unit}, "
                 f"relative error {d['base']['relative_error']:.2%}")
    peaks = d["base_residual_peaks"]
    pos = ", ".join(f"{p['period_m'] * 1e3:.4g} mm ({p['amplitude']:.2g} {unit})" for p in peaks["position"][:3])
    tim = ", ".join(f"{p['frequency_hz']:.4g} Hz ({p['amplitude']:.2g} {unit})" for p in peaks["time"][:3])
    lines += [f"{bullet}residual peaks against position: {pos}", f"{bullet}residual peaks against time: {tim}", ""]
    lines.append(f"{h}Effects found")
    if not d["effects"]:
        lines.append(f"{bullet}{'no significant unmodelled effect' if result.complete else 'no catalogued effect is significant'}")
    for e in d["effects"]:
        params = ", ".join(f"{k} = {_num(v)}" + (f" {unit}" if k == "amplitude" else "")
                           for k, v in e["params"].items() if k not in ("sin", "cos") and not _long(v))
        lines.append(f"{bullet}{e['kind']}: {params}")
        lines.append(f"{more}explains {e['explained_fraction']:.1%} of the base residual energy, p = {e['p_value']:.2g}, "
                     f"held-out rms -{e['holdout_gain']:.1%}")
    if not result.complete:
        lines += ["", f"{h}Where the residual lives"]
        lines.append(f"{bullet}{result.floor.unexplained(result.final.residual_rms):.0%} of the final "
                     f"residual's energy is above the floor: {result.where_final.sentence}")
        if d["effects"]:
            lines.append(f"{bullet}before the effects: {result.where_base.sentence}")
    lines += ["", f"{h}Before and after"]
    ho = d["holdout"]
    lines.append(f"{bullet}whole record: relative error {d['base']['relative_error']:.2%} -> {d['final']['relative_error']:.2%}, "
                 f"rms {d['base']['residual_rms']:.4g} -> {d['final']['residual_rms']:.4g}")
    lines.append(f"{bullet}fitting part: relative error {ho['base_fit_relative_error']:.2%} -> {ho['final_fit_relative_error']:.2%}, "
                 f"rms {ho['base_fit_residual_rms']:.4g} -> {ho['final_fit_residual_rms']:.4g}")
    lines.append(f"{bullet}held-out part: relative error {ho['base_relative_error']:.2%} -> {ho['final_relative_error']:.2%}, "
                 f"rms {ho['base_residual_rms']:.4g} -> {ho['final_residual_rms']:.4g}")
    return "\n".join(lines) + "\n"
