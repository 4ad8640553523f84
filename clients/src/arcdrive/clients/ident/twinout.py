"""``analyze … --twin-out TWIN.toml``: a twin of the measured axis, from the fitted model.

The base fit gives the stage (M, B, f_c, the declared ripple, the offset as the declared
disturbance Δ of eq. (4)); every accepted effect becomes the twin's own representation of its
kind (each family's ``twin()``; one family per kind of ``protocol.effects.KINDS``):

| analyzer kind | twin | sign and unit |
|---|---|---|
| position_periodic | `[[effects]] position_periodic` | u = … + s sin + c cos: the stage feels −(s sin + c cos) = A sin(θ + atan2(c, s) + π) |
| time_periodic | `[[effects]] time_periodic` | as above, phase moved to the recording's first sample (the twin's t = 0) |
| position_spring | `[[effects]] cable_spring`, centre 0 | u = … + k y: the stage feels −k y (the offset stays Δ) |
| friction_asymmetry | `[[effects]] friction_asymmetry` | δB, δf_c as fitted (with `coulomb = "sign"` the offset carries δf_c) |
| stribeck | `[friction] stiction_v`, `stribeck_velocity_m_s`, ξ = 2 | f_s = f_c + excess (below f_c for a negative excess) |
| friction_map | `[[effects]] friction_map` | the knots, δf_c and δB at each (the first knot's 0: the base f_c and B are its levels) |
| input_delay | `[[effects]] input_delay` | the delay beyond the zero-order hold's half sample when the model took the input at its time stamp (`hold = "sample"`) |
| parameter_drift | `payload_step` (mass) or a `disturbance` step (offset) | time from the recording's first sample |

Values are in the twin's unit, the recording's input column (V): with a model in N (input
× gain) each force is divided by the gain, and its comment gives the fitted value in N and the
gain. Every value carries where it came from.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from arcdrive.protocol.errors import AnalysisError

from .result import AnalysisResult
from .catalogue import FAMILIES
from .twindraft import TwinDraft, Value

STROKE_MARGIN = 0.1  # hard stops this fraction of the travel beyond the positions recorded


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
    d.put("stage", "mass_v_per_m_s2", d.force(theta["mass"]), d.said("M", theta["mass"], d.mass_unit))
    b = theta.get("viscous", 0.0)
    d.put("friction", "viscous_v_per_m_s", d.force(b), d.said("B", b, f"{unit}·s/m"))
    fc = theta.get("coulomb", 0.0)
    shape = {"sign": "sgn(v)", "smooth": f"(2/π) atan({spec.coulomb_slope_s_per_m:g} v), the twin's sgn with stiction",
             "none": "none declared"}[spec.coulomb]
    d.put("friction", "coulomb_v", d.force(fc), d.said(f"f_c, {shape}", fc, unit))
    d.put("friction", "stiction_v", d.force(fc), "f_s = f_c: the base model has no Stribeck term")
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
    d.effects.append(("disturbance", [Value("offset_v", d.force(-offset), d.said("Δ = -d, the offset", -offset, unit))]))
    for effect in () if base else result.effects:
        FAMILIES[effect.kind].twin(d, effect, result)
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


def _quantum(y: np.ndarray) -> float:
    """The encoder's count: the smallest step between samples (1 nm when none is seen)."""
    steps = np.abs(np.diff(y))
    steps = steps[steps > 1e-12]
    return float(steps.min()) if steps.size else 1e-9


def _num(v: float | tuple[float, ...]) -> str:
    if isinstance(v, tuple):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    text = f"{float(v):.10g}"
    return text if any(c in text for c in ".e") else text + ".0"
