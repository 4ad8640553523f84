"""The laws by ``ControlLaw`` (one registry line each), and a law together with its explicit
state: ``Controller.step(y_m, ref) -> Command``.

A law is pure (``law.step(state, y, ref) -> (state, command)``) and exposes what it adapts
through ``law.parameters(state)`` and, where ``supports_extensions``, takes law extensions
through ``law.extended(specs, state)``; nobody outside reads its internals.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from arcdrive.protocol.enums import ControlLaw
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.messages import BasisSpec
from arcdrive.protocol.settings import Key, declared, interval, within
from arcdrive.protocol.units import respelled, unit_of
from arcdrive.service.law.command import Command, Parameter
from arcdrive.service.law.dcarc import GAMMA_DCARC1, GAMMA_DCARC2, Dcarc, DcarcConfig
from arcdrive.service.law.pid import Pid, PidConfig
from arcdrive.service.law.robust import RobustGains
from arcdrive.service.trajectory.base import TrajectorySample

Law = Dcarc | Pid


@dataclass(frozen=True, slots=True)
class LawEntry:
    make: Callable[[Any], Law]            # the law from its config
    config: type                          # its frozen config dataclass (gains are its fields)
    preset: Mapping[str, Any] = field(default_factory=dict)   # what sets this law apart
    nested: Mapping[str, type] = field(default_factory=dict)  # sub-tables: name -> dataclass


_DCARC_NESTED = {"robust": RobustGains}
LAWS: dict[ControlLaw, LawEntry] = {
    ControlLaw.DCARC1: LawEntry(Dcarc, DcarcConfig, {"gamma": GAMMA_DCARC1}, _DCARC_NESTED),
    ControlLaw.DCARC2: LawEntry(Dcarc, DcarcConfig, {"gamma": GAMMA_DCARC2}, _DCARC_NESTED),
    ControlLaw.PID: LawEntry(Pid, PidConfig),
}
LAW_NAMES = tuple(law.name for law in LAWS)
_NOT_GAINS = frozenset({"sample_period_s", "extensions"})   # set by the loop, not by a config


def law_of(name: str | ControlLaw) -> ControlLaw:
    if isinstance(name, ControlLaw):
        return name
    try:
        return ControlLaw[name]
    except KeyError:
        raise ConfigError(f"law = {name!r}; accepted: {', '.join(LAW_NAMES)}") from None


def gain_keys(law: str | ControlLaw) -> tuple[str, ...]:
    """The keys ``[axes.<name>.law]`` accepts for ``law``, besides ``name``."""
    entry = LAWS[law_of(law)]
    return tuple(f.name for f in dataclasses.fields(entry.config) if f.name not in _NOT_GAINS)


def _value(where: str, value: Any, default: Any, nested: type | None, key: Key | None) -> Any:
    if nested is not None:
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where} = {value!r}; a table is accepted")
        keys = declared(nested)
        return nested(**{k: _value(f"{where}.{k}", v, getattr(default, k, None), None,
                                   keys[k].metadata["key"] if k in keys else None)
                         for k, v in _known(where, value, nested).items()})
    if isinstance(default, tuple):
        if not isinstance(value, (list, tuple)) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise ConfigError(f"{where} = {value!r}; a list of numbers is accepted")
        return tuple(type(default[0])(v) if default else float(v) for v in value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where} = {value!r}; a number is accepted")
    if key is not None and not within(key, value):
        unit = unit_of(where.rsplit(".", 1)[-1])
        raise ConfigError(f"{where} = {value!r}; a number in {interval(key)}"
                          + (f" {unit}" if unit else "") + " is accepted")
    return float(value)


def _known(where: str, gains: Mapping[str, Any], cls: type) -> Mapping[str, Any]:
    accepted = [f.name for f in dataclasses.fields(cls) if f.name not in _NOT_GAINS]
    for key in gains:
        if respelled(key) in accepted:
            raise ConfigError(f"{where}.{key} is no longer a key; it is spelled {respelled(key)} "
                              "(one unit-suffix rule for every config key and message field)")
        if key not in accepted:
            raise ConfigError(f"{where}.{key} is not a gain of this law; accepted: "
                              + ", ".join(accepted))
    return gains


def make_law(name: str | ControlLaw, gains: Mapping[str, Any] | None = None,
             where: str = "law", **config: Any) -> Law:
    """The law ``name`` with the paper's settings, changed by ``gains`` (as a config file
    gives them, checked and named by ``where``) and by ``config`` (sample_period_s,
    extensions: what the loop sets)."""
    entry = LAWS[law_of(name)]
    defaults = entry.config()
    changes = dict(entry.preset)
    keys = declared(entry.config)
    for key, value in _known(where, gains or {}, entry.config).items():
        changes[key] = _value(f"{where}.{key}", value, getattr(defaults, key),
                              entry.nested.get(key), keys[key].metadata["key"] if key in keys else None)
    try:
        return entry.make(entry.config(**(changes | config)))
    except TypeError as err:           # a bad keyword from code, not from a file
        raise ConfigError(f"{where}: {err}") from None


class Controller:
    def __init__(self, law: Law, y0_m: float = 0.0) -> None:
        self.law = law
        self.state: Any = law.initial_state(y0_m)     # the state of whichever law runs

    def reset(self, y0_m: float) -> None:
        self.state = self.law.initial_state(y0_m)

    def step(self, y_m: float, ref: TrajectorySample, dt_s: float | None = None) -> Command:
        """``dt_s`` only when the time since the previous step was not one T_s."""
        self.state, command = self.law.step(self.state, y_m, ref, dt_s)
        return command

    def parameters(self) -> tuple[Parameter, ...]:
        """What the law adapts, with bounds; () for a law that adapts nothing."""
        return self.law.parameters(self.state)

    def extend(self, extensions: tuple[BasisSpec, ...]) -> None:
        """Run the law with ``extensions`` from now on, keeping what it has adapted."""
        self.law, self.state = self.law.extended(tuple(extensions), self.state)

    @property
    def theta(self) -> tuple[float, ...] | None:
        """θ̂ for adaptive laws, None for a law that adapts nothing."""
        params = self.parameters()
        return tuple(p.value for p in params) if params else None
