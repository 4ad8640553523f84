"""The base model to fit, and its TOML file format.

With no file, the base model is the paper's design model, eq. (7) of Xu & Yao (2000):
``u = M ÿ + B ẏ + A_f S_f(ẏ) + A_rᵀ S_r(y) + d`` with S_f(v) = (2/π) atan(1000 v), the ripple
harmonics 1, 3, 5 of the pitch P = 60 mm (sin and cos each) and an offset d, input in V.

A model file declares any subset; every key is optional and takes the default below::

    [input]
    unit = "V"                      # "V" or "N": the unit of the input column
    gain = 1.0                      # multiplies the input column (e.g. 35.15 N/V), unit/unit
    hold = "zoh"                    # "zoh": the input is a command held over each sample
                                    # (it acts half a sample late); "sample": take it as is

    [terms]
    mass = true                     # M ÿ
    viscous = true                  # B ẏ
    coulomb = "smooth"              # "smooth" (2/π)atan(slope·v), "sign" sgn(v), or "none"
    coulomb_slope_s_per_m = 1000.0  # the slope of the smooth S_f, s/m
    offset = true                   # constant d

    [ripple]
    pitch_m = 0.06                  # m, pitch of the position-periodic force
    harmonics = [1, 3, 5]           # positive integers; [] for none

    [filter]
    cutoff_hz = 100.0               # Hz, zero-phase Butterworth low-pass of position and input
    order = 4                       # Butterworth order (run forward and backward)
    edge_samples = 50               # samples dropped at each edge after filtering
    decimation = 0                  # keep 1 of every N samples; 0 picks fs / (2.5 cutoff)

    [analysis]
    holdout_fraction = 0.3          # last part of the record, by time, kept out of every fit
    alpha = 0.01                    # significance level after the search correction
    min_holdout_gain = 0.01         # an effect must lower the held-out rms by this fraction
    max_effects = 6                 # at most this many effects are added
    search = ["position_periodic", "time_periodic", "position_spring",
              "friction_asymmetry", "stribeck", "input_delay", "parameter_drift",
              "friction_map"]

An unknown section or key, or a value of the wrong kind, raises ConfigError naming the key,
the value and what is accepted.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

from arcdrive.protocol.effects import KINDS as EFFECT_KINDS
from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime.table import Table
from arcdrive.runtime.tomlfile import parse_toml

KINDS = tuple(info.name for info in EFFECT_KINDS.values())  # every family, in the protocol's order
INPUT_UNITS = ("V", "N")
INPUT_HOLDS = ("zoh", "sample")
COULOMB_FORMS = ("smooth", "sign", "none")


@dataclass(frozen=True, slots=True)
class ModelSpec:
    """What to fit and how to prepare the data; defaults are the paper's eq. (7) at 2.5 kHz."""

    input_unit: str = "V"
    input_gain: float = 1.0
    input_hold: str = "zoh"
    mass: bool = True
    viscous: bool = True
    coulomb: str = "smooth"
    coulomb_slope_s_per_m: float = 1000.0
    offset: bool = True
    ripple_pitch_m: float = 0.06
    ripple_harmonics: tuple[int, ...] = (1, 3, 5)
    cutoff_hz: float = 100.0
    filter_order: int = 4
    edge_samples: int = 50
    decimation: int = 0
    holdout_fraction: float = 0.3
    alpha: float = 0.01
    min_holdout_gain: float = 0.01
    max_effects: int = 6
    search: tuple[str, ...] = KINDS
    name: str = "dcarc eq. (7)"


# section -> {key: (field name, checker)}; each checker returns the parsed value or raises
def _bool(v: Any) -> bool:
    if not isinstance(v, bool):
        raise TypeError("true or false")
    return v


def _choice(options: tuple[str, ...]):
    def check(v: Any) -> str:
        if v is False and "none" in options:
            return "none"
        if not isinstance(v, str) or v not in options:
            raise TypeError(" or ".join(repr(o) for o in options))
        return v

    return check


def _positive(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
        raise TypeError("a number > 0")
    return float(v)


def _fraction(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < 1:
        raise TypeError("a number between 0 and 1 (exclusive)")
    return float(v)


def _count(lowest: int):
    def check(v: Any) -> int:
        if isinstance(v, bool) or not isinstance(v, int) or v < lowest:
            raise TypeError(f"an integer >= {lowest}")
        return v

    return check


def _harmonics(v: Any) -> tuple[int, ...]:
    if not isinstance(v, list) or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in v):
        raise TypeError("a list of positive integers, e.g. [1, 3, 5]")
    return tuple(dict.fromkeys(v))


def _kinds(v: Any) -> tuple[str, ...]:
    if not isinstance(v, list) or any(k not in KINDS for k in v):
        raise TypeError("a list drawn from " + ", ".join(KINDS))
    return tuple(dict.fromkeys(v))


SCHEMA: dict[str, dict[str, tuple[str, Any]]] = {
    "input": {"unit": ("input_unit", _choice(INPUT_UNITS)), "gain": ("input_gain", _positive),
              "hold": ("input_hold", _choice(INPUT_HOLDS))},
    "terms": {
        "mass": ("mass", _bool),
        "viscous": ("viscous", _bool),
        "coulomb": ("coulomb", _choice(COULOMB_FORMS)),
        "coulomb_slope_s_per_m": ("coulomb_slope_s_per_m", _positive),
        "offset": ("offset", _bool),
    },
    "ripple": {"pitch_m": ("ripple_pitch_m", _positive), "harmonics": ("ripple_harmonics", _harmonics)},
    "filter": {
        "cutoff_hz": ("cutoff_hz", _positive),
        "order": ("filter_order", _count(1)),
        "edge_samples": ("edge_samples", _count(0)),
        "decimation": ("decimation", _count(0)),
    },
    "analysis": {
        "holdout_fraction": ("holdout_fraction", _fraction),
        "alpha": ("alpha", _fraction),
        "min_holdout_gain": ("min_holdout_gain", _fraction),
        "max_effects": ("max_effects", _count(0)),
        "search": ("search", _kinds),
    },
}
assert {f for sec in SCHEMA.values() for f, _ in sec.values()} | {"name"} == {f.name for f in fields(ModelSpec)}


def parse_model(data: dict[str, Any], name: str = "model") -> ModelSpec:
    """A parsed TOML table -> ModelSpec. Raises ConfigError on any key it does not accept."""
    values: dict[str, Any] = {"name": name}
    for section, table in data.items():
        keys = SCHEMA.get(section)
        if keys is None:
            raise ConfigError(f"{name}: unknown section [{section}]; accepted: {', '.join(f'[{s}]' for s in SCHEMA)}")
        if not isinstance(table, dict):
            raise ConfigError(f"{name}: {section} = {table!r} must be a table [{section}]")
        t = Table(table, section)
        try:
            for key, (field, check) in keys.items():
                if (value := t.checked(key, check, None)) is not None:
                    values[field] = value
            t.done()
        except ConfigError as err:
            raise ConfigError(f"{name}: {err}") from None
    spec = ModelSpec(**values)
    if not (spec.mass or spec.viscous or spec.coulomb != "none" or spec.offset or spec.ripple_harmonics):
        raise ConfigError(f"{name}: the model declares no term at all; enable at least one in [terms] or [ripple]")
    return spec


def bundled_models() -> list[str]:
    """Names of the model files shipped in ``arcdrive.clients.ident.models``."""
    root = resources.files("arcdrive.clients.ident") / "models"
    return sorted(p.name.removesuffix(".toml") for p in root.iterdir() if p.name.endswith(".toml"))


def load_model(source: str | Path | None) -> ModelSpec:
    """None -> the default eq. (7) model; a bundled name ("emps") or a path -> its ModelSpec."""
    if source is None:
        return ModelSpec()
    path = Path(source)
    if not path.exists() and str(source) in bundled_models():
        text = (resources.files("arcdrive.clients.ident") / "models" / f"{source}.toml").read_text()
        name = str(source)
    else:
        try:
            text = path.read_text()
        except OSError as err:
            raise ConfigError(f"model file {path}: cannot read it ({err.strerror}); bundled models: {', '.join(bundled_models())}") from err
        name = path.name
    return parse_model(parse_toml(text, f"model file {name}"), name)
