"""``analyze … --twin-out TWIN.toml``: a twin of the measured axis, from the fitted model.

The base fit gives the stage (M, B, f_c, the declared ripple, the offset as the declared
disturbance Δ of eq. (4)); every accepted effect becomes the twin's own representation of its
kind (one writer per kind of ``protocol.effects.KINDS``):

| analyzer kind | twin | sign and unit |
|---|---|---|
| position_periodic | `[[effects]] position_periodic` | u = … + s sin + c cos: the stage feels −(s sin + c cos) = A sin(θ + atan2(c, s) + π) |
| time_periodic | `[[effects]] time_periodic` | as above, phase moved to the recording's first sample (the twin's t = 0) |
| position_spring | `[[effects]] cable_spring`, centre 0 | u = … + k y: the stage feels −k y (the offset stays Δ) |
| friction_asymmetry | `[[effects]] friction_asymmetry` | δB, δf_c as fitted (with `coulomb = "sign"` the offset carries δf_c) |
| stribeck | `[friction] stiction_V`, `stribeck_velocity_mps`, ξ = 2 | f_s = f_c + excess (below f_c for a negative excess) |
| input_delay | `[[effects]] input_delay` | the delay beyond the zero-order hold's half sample when the model took the input at its time stamp (`hold = "sample"`) |
| parameter_drift | `payload_step` (mass) or a `disturbance` step (offset) | time from the recording's first sample |

Values are in the twin's unit, the recording's input column (V): with a model in N (input
× gain) each force is divided by the gain, and its comment gives the fitted value in N and the
gain. Every value carries where it came from.
"""
from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from arcdrive.protocol.effects import KINDS
from arcdrive.protocol.errors import AnalysisError

from .analysis import AnalysisResult, Effect

STROKE_MARGIN = 0.1  # hard stops this fraction of the travel beyond the positions recorded


@dataclass(frozen=True, slots=True)
class Value:
    key: str
    value: float
    comment: str


@dataclass
class TwinDraft:
    """The twin file being built: sections of values, and the effects list."""

    gain: float
    unit: str
    source: str
    t0_s: float
    sections: dict[str, list[Value]] = field(default_factory=dict)
    effects: list[tuple[str, list[Value]]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # what was found but not written, and why

    def force(self, fitted: float) -> float:
        """A fitted force coefficient in the twin's unit (the input column's)."""
        return fitted / self.gain

    def said(self, what: str, fitted: float, unit: str) -> str:
        """The comment: what it is, the fitted value in the model's unit, where from."""
        scale = f" / {self.gain:.10g} {self.unit}/V" if self.gain != 1.0 else ""
        return f"{what}: {fitted:.7g} {unit}{scale}; {self.source}"

    def put(self, section: str, key: str, value: float, comment: str) -> None:
        self.sections.setdefault(section, [])
        self.sections[section] = [v for v in self.sections[section] if v.key != key]
        self.sections[section].append(Value(key, value, comment))


def _position_periodic(d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
    p = e.params
    d.effects.append(("position_periodic", [
        Value("period_m", p["period_m"], f"P, fitted; {d.source}"),
        Value("amplitude_V", d.force(p["amplitude"]), d.said("amplitude", p["amplitude"], d.unit)),
        Value("phase_rad", _wrap(math.atan2(p["cos"], p["sin"]) + math.pi),
              "the force on the stage is -(sin·s + cos·c) of the fit"),
    ]))


def _time_periodic(d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
    p = e.params
    phase = math.atan2(p["cos"], p["sin"]) + math.pi + 2.0 * math.pi * p["frequency_hz"] * d.t0_s
    d.effects.append(("time_periodic", [
        Value("frequency_hz", p["frequency_hz"], f"f, fitted; {d.source}"),
        Value("amplitude_V", d.force(p["amplitude"]), d.said("amplitude", p["amplitude"], d.unit)),
        Value("phase_rad", _wrap(phase), f"at the recording's first sample (t = {d.t0_s:.6g} s), the twin's t = 0"),
    ]))


def _position_spring(d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
    k = r.final.parameters[f"{e.label}.stiffness"]
    d.effects.append(("cable_spring", [
        Value("stiffness_V_per_m", d.force(k), d.said("k", k, f"{d.unit}/m")),
        Value("centre_m", 0.0, "the constant part is the offset (the disturbance entry)"),
    ]))


def _friction_asymmetry(d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
    theta = r.final.parameters
    dv = theta[f"{e.label}.abs_v"]
    values = [Value("viscous_delta_V_per_mps", d.force(dv), d.said("δB (+ for v > 0)", dv, f"{d.unit}·s/m"))]
    dc = theta.get(f"{e.label}.abs_coulomb")
    if dc is not None:
        values.append(Value("coulomb_delta_V", d.force(dc), d.said("δf_c (+ for v > 0)", dc, d.unit)))
    d.effects.append(("friction_asymmetry", values))


def _stribeck(d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
    excess = r.final.parameters[f"{e.label}.excess"]
    fc = r.final.parameters.get("coulomb", 0.0)
    vs = e.params["velocity_scale_mps"]
    fc_twin, fs_twin, how = _twin_friction(r, fc, excess, vs)
    d.put("friction", "coulomb_V", d.force(fc_twin), d.said(f"f_c, {how}", fc_twin, d.unit))
    d.put("friction", "stiction_V", d.force(fs_twin), d.said(f"f_s = f_c + Stribeck excess, {how}", fs_twin, d.unit))
    d.put("friction", "stribeck_velocity_mps", vs, f"v_s, fitted; {d.source}")
    d.put("friction", "stribeck_exponent", 2.0, "ξ: the analyzer's shape exp(-(v/v_s)²)")


def _twin_friction(r: AnalysisResult, fc: float, excess: float, vs: float) -> tuple[float, float, str]:
    """(f_c, f_s) of the twin's sgn-shaped Stribeck curve f_c + (f_s − f_c) g, g = exp(−(v/v_s)²).

    With ``coulomb = "sign"`` the fitted curve is that one (f_s = f_c + excess). With the smooth
    S_f the fitted magnitude (f_c + excess g)|S_f(v)| falls to 0 at rest, which a twin with
    stiction cannot: f_c, f_s are then the least-squares match of the two curves over the
    recorded velocities where |S_f| ≥ 1/2 (below, the twin is stuck or breaking away).
    """
    from .regress import coulomb_shape

    if r.spec.coulomb != "smooth":
        return fc, fc + excess, "sgn(v)"
    v = np.abs(r.prep.v)
    shape = np.abs(coulomb_shape(r.spec, v))
    keep = shape >= 0.5
    if keep.sum() < 10:
        return fc, fc + excess, "as fitted"
    g = np.exp(-np.square(v[keep] / vs))
    fitted = (fc + excess * g) * shape[keep]
    (a, b), *_ = np.linalg.lstsq(np.column_stack([1.0 - g, g]), fitted, rcond=None)
    return float(a), float(b), "the fitted smooth curve matched by sgn over the recorded speeds"


def _input_delay(d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
    found = e.params["delay_s"]
    # the twin holds each command over its sample (acting half a sample late on average); a
    # model that took the input at its time stamp measured that half sample too
    hold = 0.5 / r.prep.fs_hz if r.spec.input_hold == "sample" else 0.0
    delay = found - hold
    if delay <= 0.0:
        d.notes.append(f"input_delay: {found * 1e3:.3g} ms after the time stamp, within the zero-order "
                       "hold's own half sample; no delay added")
        return
    d.effects.append(("input_delay", [Value("delay_s", delay, f"{found * 1e3:.4g} ms fitted"
                                            + (f" less the hold's half sample {hold * 1e3:.3g} ms" if hold else "")
                                            + f"; {d.source}")]))


def _parameter_drift(d: TwinDraft, e: Effect, r: AnalysisResult) -> None:
    p = e.params
    t = p["time_s"] - d.t0_s
    if p["parameter"] == "mass":
        d.effects.append(("payload_step", [
            Value("time_s", t, f"from the recording's first sample; {d.source}"),
            Value("mass_delta_V_per_mps2", d.force(p["change"]), d.said("ΔM", p["change"], _mass_unit(d))),
        ]))
    else:
        d.effects.append(("disturbance", [
            Value("step_V", d.force(-p["change"]), d.said("-Δd (the stage feels -d)", -p["change"], d.unit)),
            Value("step_time_s", t, f"from the recording's first sample; {d.source}"),
        ]))


WRITERS: dict[str, Callable[[TwinDraft, Effect, AnalysisResult], None]] = {
    "position_periodic": _position_periodic,
    "time_periodic": _time_periodic,
    "position_spring": _position_spring,
    "friction_asymmetry": _friction_asymmetry,
    "stribeck": _stribeck,
    "input_delay": _input_delay,
    "parameter_drift": _parameter_drift,
}
assert set(WRITERS) == {info.name for info in KINDS.values()}, "one twin writer per effect kind"


def twin_toml(result: AnalysisResult, source: str, input_scale: float = 1.0) -> str:
    """The twin config (TOML text with a comment on every value) of the axis ``result`` fitted:
    the final fit with every accepted effect.

    ``input_scale`` is what turned the recording's input column into the model's unit (the
    ``--columns input=COL*SCALE`` factor); the model's own ``[input] gain`` is added to it.
    """
    return _toml(result, source, input_scale, base=False)


def base_toml(result: AnalysisResult, source: str, input_scale: float = 1.0) -> str:
    """The rigid base model alone (the base fit: M, B, f_c, ripple, offset): the baseline a
    replay of the twin is measured beside."""
    return _toml(result, source, input_scale, base=True)


def _toml(result: AnalysisResult, source: str, input_scale: float, base: bool) -> str:
    spec, prep = result.spec, result.prep
    theta = (result.base if base else result.final).parameters
    if "mass" not in theta:
        raise AnalysisError("--twin-out needs the mass term in the model ([terms] mass = true): a "
                            "twin without a mass cannot be simulated")
    unit = spec.input_unit
    what = "base fit" if base else "final fit"
    d = TwinDraft(input_scale * spec.input_gain, unit,
                  f"{what}, analyze {Path(source).name} (model {spec.name})", float(prep.t_full[0]))
    d.put("stage", "mass_V_per_mps2", d.force(theta["mass"]), d.said("M", theta["mass"], _mass_unit(d)))
    b = theta.get("viscous", 0.0)
    d.put("friction", "viscous_V_per_mps", d.force(b), d.said("B", b, f"{unit}·s/m"))
    fc = theta.get("coulomb", 0.0)
    shape = {"sign": "sgn(v)", "smooth": f"(2/π) atan({spec.coulomb_slope_s_per_m:g} v), the twin's sgn with stiction",
             "none": "none declared"}[spec.coulomb]
    d.put("friction", "coulomb_V", d.force(fc), d.said(f"f_c, {shape}", fc, unit))
    d.put("friction", "stiction_V", d.force(fc), "f_s = f_c: the base model has no Stribeck term")
    harmonics = [(k, d.force(theta[f"ripple_{k}s"]), d.force(theta[f"ripple_{k}c"])) for k in spec.ripple_harmonics]
    if harmonics:
        d.put("ripple", "pitch_m", spec.ripple_pitch_m, f"P, declared by the model; {d.source}")
    y = prep.y_raw
    travel = float(np.ptp(y))
    margin = max(STROKE_MARGIN * travel, 1e-3)
    fs = prep.fs_hz
    d.put("options", "sample_period_s", 1.0 / fs, f"the recording's sample period ({fs:.6g} Hz)")
    d.put("options", "encoder_resolution_m", _quantum(y), "the smallest position step of the recording")
    d.put("options", "stroke_min_m", float(y.min()) - margin, "hard stop: the lowest position recorded less 10 % of the travel")
    d.put("options", "stroke_max_m", float(y.max()) + margin, "hard stop: the highest position recorded plus 10 % of the travel")
    offset = theta.get("offset", 0.0)
    d.effects.append(("disturbance", [Value("offset_V", d.force(-offset), d.said("Δ = -d, the offset", -offset, unit))]))
    for effect in () if base else result.effects:
        WRITERS[effect.kind](d, effect, result)
    text = _render(d, harmonics, result, base)
    tomllib.loads(text)  # what we write must read back
    return text


def _render(d: TwinDraft, harmonics: list[tuple[int, float, float]], result: AnalysisResult, base: bool) -> str:
    title = "The rigid base model of the measured axis" if base else "A twin of the measured axis"
    fit = result.base if base else result.final
    lines = [f"# {title}: {d.source}.",
             "# Written by `arcdrive analyze --twin-out`; every value in the unit of the recording's input",
             "# column (V), each with the fitted value and where it came from. Check it with `arcdrive replay`.",
             f"# Relative error of this fit (inverse dynamics) {fit.relative_error:.4%}"
             + ("." if base else f"; the base fit alone {result.base.relative_error:.4%}.")]
    lines += [f"# {note}" for note in d.notes]
    for section in ("stage", "friction", "ripple", "options"):
        values = d.sections.get(section, [])
        if section == "ripple":
            lines += ["", "[ripple]"]
            lines += [f"{v.key} = {_num(v.value)}  # {v.comment}" for v in values]
            body = ", ".join(f"[{k}, {_num(a)}, {_num(b)}]" for k, a, b in harmonics)
            lines.append(f"harmonics = [{body}]  # [order, sin_V, cos_V] of the declared ripple, fitted"
                         if harmonics else "harmonics = []  # the model declares no ripple")
            continue
        if not values:
            continue
        lines += ["", f"[{section}]"]
        lines += [f"{v.key} = {_num(v.value)}  # {v.comment}" for v in values]
    for kind, values in d.effects:
        lines += ["", "[[effects]]", f'kind = "{kind}"']
        lines += [f"{v.key} = {_num(v.value)}  # {v.comment}" for v in values]
    return "\n".join(lines) + "\n"


def base_path(twin_path: str | Path) -> Path:
    """Where ``--twin-out TWIN.toml`` puts the rigid base model: TWIN.base.toml."""
    p = Path(twin_path)
    return p.with_name(p.stem + ".base" + (p.suffix or ".toml"))


def write_twin(result: AnalysisResult, source: str, path: str | Path, input_scale: float = 1.0) -> tuple[Path, Path]:
    """TWIN.toml (the twin) and TWIN.base.toml (the rigid base model beside it)."""
    path = Path(path)
    path.write_text(twin_toml(result, source, input_scale))
    base = base_path(path)
    base.write_text(base_toml(result, source, input_scale))
    return path, base


def _mass_unit(d: TwinDraft) -> str:
    return "kg" if d.unit == "N" else f"{d.unit}/(m/s²)"


def _quantum(y: np.ndarray) -> float:
    """The encoder's count: the smallest step between samples (1 nm when none is seen)."""
    steps = np.abs(np.diff(y))
    steps = steps[steps > 1e-12]
    return float(steps.min()) if steps.size else 1e-9


def _wrap(phase: float) -> float:
    return math.remainder(phase, 2.0 * math.pi)


def _num(v: float) -> str:
    text = f"{float(v):.10g}"
    return text if any(c in text for c in ".e") else text + ".0"
