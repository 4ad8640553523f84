"""Twin configuration from TOML (or an equivalent dict): declared stage and undeclared effects.

    [stage]
    mass_v_per_m_s2 = 0.06                  # M; 0.02 without the 20 lb payload
    [friction]                               # eq. (3), friction opposing motion
    viscous_v_per_m_s = 0.25
    coulomb_v = 0.06
    stiction_v = 0.08
    stribeck_velocity_m_s = 0.005
    stribeck_exponent = 2.0
    [ripple]                                 # eq. (5)
    pitch_m = 0.060
    harmonics = [[1, 0.025, -0.010], [3, 0.012, 0.008], [5, -0.006, 0.004]]  # [order, sin_V, cos_V]
    [options]
    sample_period_s = 0.0004
    encoder_resolution_m = 1e-6
    stroke_min_m = -0.2
    stroke_max_m = 0.2
    input_limit_v = 5.0                      # omit for no saturation
    computation_delay_samples = 0            # 0 or 1
    current_loop_tau_s = 0.0                 # 0 = ideal current loop
    noise_std_m = 0.0
    seed = 0
    [[effects]]                              # undeclared: the controller never sees these
    kind = "position_periodic"               # see EFFECT_KINDS for every kind and its keys
    period_m = 0.0237                        # required: an example
    amplitude_v = 0.01                       # required: an example
    phase_rad = 0.0
    [[effects]]
    kind = "input_delay"                     # the drive force acts delay_s after the command
    delay_s = 0.0003                         # any delay up to 1 s, fractions of T_s included

``stiction_v`` below ``coulomb_v`` is a friction that rises with speed at low speed (a
negative Stribeck excess, measured on the EMPS rig). ``arcdrive analyze --twin-out`` writes
this format from a recording.

Every section and key is optional (an effect's without a default excepted); an unknown one is
an error that names it and lists what is accepted, and a number outside the range ``TABLES``
declares for it an error that names the key and the range. Effect keys match
case-insensitively (``Period_M`` is ``period_m``).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from arcdrive.protocol.effects import EffectKind
from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime.settings import REQUIRED, read_numbers, setting
from arcdrive.runtime.table import Table
from arcdrive.runtime.tomlfile import read_toml
from arcdrive.protocol.units import respelled
from arcdrive.twin.effects import EFFECTS, Effects, FrictionAsymmetry, FrictionMap, InputDelay, PayloadStep
from arcdrive.twin.params import FrictionParams, RippleParams, StageParams, TwinOptions

# both derived from arcdrive.twin.effects.EFFECTS: a config name -> its effect, and its kind
EFFECT_KINDS: dict[str, type] = {name: cls for name, (cls, _) in EFFECTS.items()}
KIND_OF: dict[str, EffectKind | None] = {name: kind for name, (_, kind) in EFFECTS.items()}
_SECTIONS = {"stage", "friction", "ripple", "options", "effects"}
_PARTS = {"friction", "ripple", "options"}   # StageParams fields that are sections of their own
_STAGE_KEYS = {f.name for f in dataclasses.fields(StageParams)} - _PARTS   # what [stage] holds


@dataclass(frozen=True, slots=True)
class EffectEntry:
    """[[effects]]: what each entry holds besides the keys of its kind's effect."""
    kind: str = setting(REQUIRED, "the effect: a name of EFFECT_KINDS")


def _effect_tables() -> dict[str, type]:
    names: dict[type, list[str]] = {}
    for name, cls in EFFECT_KINDS.items():
        names.setdefault(cls, []).append(name)
    return {f"effects: {', '.join(kinds)}": cls for cls, kinds in names.items()}


# The twin's config tables whose keys are declared with ``setting``, by their TOML path; an
# [[effects]] entry holds ``kind`` and the keys of that kind's effect (after the colon).
TABLES: dict[str, type] = {"stage": StageParams, "friction": FrictionParams, "ripple": RippleParams,
                           "options": TwinOptions, "effects": EffectEntry, **_effect_tables()}


def load_twin_config(source: str | Path | dict[str, Any]) -> tuple[StageParams, Effects]:
    """Parse a twin config file (path) or an already-parsed dict into (StageParams, Effects)."""
    data = read_toml(source, "twin config")
    unknown = set(data) - _SECTIONS
    if unknown:
        raise ConfigError(f"twin config: unknown section(s) {sorted(unknown)}; accepted: {sorted(_SECTIONS)}")
    friction = _build(FrictionParams, data.get("friction", {}), "friction")
    ripple_data = dict(data.get("ripple", {}))
    if "harmonics" in ripple_data:
        ripple_data["harmonics"] = tuple(tuple(h) for h in ripple_data["harmonics"])
    ripple = _build(RippleParams, ripple_data, "ripple")
    options = _build(TwinOptions, data.get("options", {}), "options")
    stage = dict(data.get("stage", {}))
    _check_keys(stage, "stage", _STAGE_KEYS)
    params = _build(StageParams, {**stage, "friction": friction, "ripple": ripple, "options": options}, "stage")
    effects = effects_from_list(data.get("effects", []))
    return params, effects


def effects_from_list(items: list[dict[str, Any]]) -> Effects:
    """[{kind = ..., key = value, ...}, ...] -> Effects."""
    additive, asym, steps, delay, fmap = [], None, [], None, None
    for i, item in enumerate(items):
        item = dict(item)
        kind = item.pop("kind", None)
        if kind not in EFFECT_KINDS:
            raise ConfigError(f"effects[{i}].kind = {kind!r}; accepted: {sorted(EFFECT_KINDS)}")
        effect = _build(EFFECT_KINDS[kind], _match_case(EFFECT_KINDS[kind], item, f"effects[{i}] ({kind})"),
                        f"effects[{i}] ({kind})")
        if isinstance(effect, FrictionAsymmetry):
            if asym is not None:
                raise ConfigError(f"effects[{i}]: friction_asymmetry given twice; give it once")
            asym = effect
        elif isinstance(effect, FrictionMap):
            if fmap is not None:
                raise ConfigError(f"effects[{i}]: friction_map given twice; give it once (one map)")
            fmap = effect
        elif isinstance(effect, PayloadStep):
            steps.append(effect)
        elif isinstance(effect, InputDelay):
            if delay is not None:
                raise ConfigError(f"effects[{i}]: input_delay given twice; give it once (one total delay)")
            delay = effect
        else:
            additive.append(effect)
    return Effects(tuple(additive), asym, tuple(steps), delay, fmap)


def parse_effect_spec(spec: str) -> dict[str, Any]:
    """``KIND:key=value,key=value`` (the CLI form) -> {kind: KIND, key: value, ...}; a list
    value is written ``key=a;b;c``."""
    kind, _, rest = spec.partition(":")
    out: dict[str, Any] = {"kind": kind.strip()}
    for pair in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, value = pair.partition("=")
        if not eq:
            raise ConfigError(f"effect spec {spec!r}: {pair!r} is not key=value")
        try:  # a list is written with ";" between its numbers (friction_map's knots)
            out[key.strip()] = (tuple(float(x) for x in value.split(";")) if ";" in value
                                else float(value))
        except ValueError as err:
            raise ConfigError(f"effect spec {spec!r}: {key.strip()} = {value!r} is not a number") from err
    return out


def _refuse_legacy(keys: Any, where: str) -> None:
    for key in keys:
        new = respelled(key)
        if new is not None:
            raise ConfigError(f"{where}: {key} is no longer a key; it is spelled {new} (one "
                              "unit-suffix rule for every config key and message field)")


def _match_case(cls: type, item: dict[str, Any], where: str) -> dict[str, Any]:
    fields = {f.name.lower(): f.name for f in dataclasses.fields(cls)}
    _refuse_legacy(item, where)
    out = {}
    for key, value in item.items():
        name = fields.get(key.lower())
        if name is None:
            raise ConfigError(f"{where}: unknown key {key!r}; accepted: {sorted(fields.values())}")
        out[name] = value
    return out


def _check_keys(values: dict[str, Any], where: str, names: set[str]) -> None:
    _refuse_legacy(values, where)
    unknown = set(values) - names
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {sorted(unknown)}; accepted: {sorted(names)}")


def _build(cls: type, values: dict[str, Any], where: str):
    names = {f.name for f in dataclasses.fields(cls)}
    _check_keys(values, where, names)
    required = {f.name for f in dataclasses.fields(cls) if f.default is dataclasses.MISSING
                and f.default_factory is dataclasses.MISSING and f.name in names}
    if required - set(values):
        raise ConfigError(f"{where}: missing key(s) {sorted(required - set(values))}; required: "
                          f"{sorted(required)}, optional: {sorted(names - required)}")
    numbers = read_numbers(Table(values, where), cls)        # each range from its declaration
    try:
        return cls(**(values | {k: v for k, v in numbers.items() if k in values}))
    except TypeError as err:
        raise ConfigError(f"{where}: {err}") from err
