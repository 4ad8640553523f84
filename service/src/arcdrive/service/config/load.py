"""Parse and validate a daemon config (TOML file or dict). Every error is a ConfigError naming
the key, the value and what is accepted; unknown keys are errors."""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from arcdrive.protocol import keys
from arcdrive.protocol.can.cyclic import SILENCE_S
from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime.zenoh_settings import check_exposure, zenoh_settings
from arcdrive.runtime.table import Table
from arcdrive.service.config.schema import (
    AxisConfig, ClockMode, DaemonConfig, DriveConfig, LoopConfig, MotionConfig, SafetyConfig,
    IntakeConfig, LawTable, StreamConfig, ZenohConfig)
from arcdrive.service.config.settings import declared, default_of, key_of, read_numbers
from arcdrive.service.drive import BACKENDS, backend_class
from arcdrive.service.streaming.recording_files import check_format
from arcdrive.service.drive.faults import FaultPlan
from arcdrive.runtime.tomlfile import read_toml
from arcdrive.service.law import LAW_NAMES, make_law


def load_config(source: str | Path | dict[str, Any]) -> DaemonConfig:
    data = read_toml(source, "config file")
    top = Table(data, "")
    # law extensions persist beside a config file unless [axes.<n>.law] names a file
    home = None if isinstance(source, dict) else Path(source).resolve().parent
    cfg = DaemonConfig(axes=_axes(top.table("axes"), home), loop=_loop(top.table("loop")),
                       zenoh=_zenoh(top.table("zenoh")), stream=_stream(top.table("stream")),
                       intake=_intake(top.table("intake")))
    top.done()
    _check_buses(cfg)
    return cfg


def _loop(t: Table) -> LoopConfig:
    clock = t.choice("clock", [m.value for m in ClockMode], default_of(LoopConfig, "clock").value)
    split = t.boolean("split", default_of(LoopConfig, "split"))
    c = LoopConfig(clock=ClockMode(clock), split=split, **read_numbers(t, LoopConfig))
    t.done()
    most = max(1, int(SILENCE_S / 2 / c.period_s + 1e-9))   # exchanges at least this often
    if c.split_every > most and "split_every" not in t.data:
        c = dataclasses.replace(c, split_every=most)         # the default, at a long period
    elif c.split and c.split_every > most:
        raise ConfigError(
            f"{t.key('split_every')} = {c.split_every} at {t.key('period_s')} = {c.period_s:g} "
            f"is {c.split_every * c.period_s * 1e3:g} ms between exchanges; the drive runs on by "
            f"itself after {SILENCE_S * 1e3:g} ms of silence, so give at most {most} (half of "
            "that)")
    return c


def _zenoh(t: Table) -> ZenohConfig:
    def given(name: str, value: Any) -> Any:
        return value if name in t.data else None   # None: over a config_file the file's value stays
    c = ZenohConfig(mode=given("mode", t.choice("mode", ("peer", "client"), "peer")),
                    listen=given("listen", t.strings("listen", ())),
                    connect=given("connect", t.strings("connect", ())),
                    multicast_scouting=given("multicast_scouting",
                                             t.boolean("multicast_scouting", False)),
                    config_file=t.optional_text("config_file"),
                    allow_insecure=t.boolean("allow_insecure", default_of(ZenohConfig, "allow_insecure")),
                    **read_numbers(t, ZenohConfig))
    t.done()
    if c.config_file is None:       # with a file, the session checks the merged config
        check_exposure(zenoh_settings_of(c).get, allow_insecure=c.allow_insecure)
    elif not Path(c.config_file).is_file():
        raise ConfigError(f"{t.key('config_file')} = {c.config_file!r} does not exist; give a "
                          "readable zenoh JSON5 config file (see deploy/router.json5)")
    return c


def zenoh_settings_of(c: ZenohConfig) -> dict[str, Any]:
    """The [zenoh] table as zenoh config keys (``arcdrive.runtime.zenoh_settings``)."""
    return zenoh_settings(mode=c.mode, listen=c.listen, connect=c.connect,
                          multicast_scouting=c.multicast_scouting,
                          connect_timeout_s=c.connect_timeout_s,
                          from_file=c.config_file is not None, default_mode="peer")


def _stream(t: Table) -> StreamConfig:
    c = StreamConfig(**read_numbers(t, StreamConfig))
    t.done()
    return c


def _intake(t: Table) -> IntakeConfig:
    c = IntakeConfig(**read_numbers(t, IntakeConfig))
    t.done()
    return c


def _axes(t: Table, home: Path | None) -> tuple[AxisConfig, ...]:
    if not t.data:
        raise ConfigError("axes is missing or empty; at least one [axes.<name>] table is required")
    axes = []
    for name in t.data:
        try:
            keys.check_axis(name)
        except ConfigError as err:
            raise ConfigError(f"axes.{name}: {err}") from None
        axes.append(_axis(name, t.table(name), home))
    t.done()
    return tuple(axes)


def _axis(name: str, t: Table, home: Path | None) -> AxisConfig:
    law, gains, extensions_file = _law(t, home, name)
    record = t.optional_text("record_path")
    if record is not None:
        try:
            check_format(record)
        except ConfigError as err:
            raise ConfigError(f"axes.{name}.{err}") from None
    a = AxisConfig(name=name, law=law, law_gains=gains, extensions_file=extensions_file,
                   record_path=record,
                   record_required=t.boolean("record_required", default_of(AxisConfig, "record_required")),
                   **read_numbers(t, AxisConfig),
                   drive=_drive(t.table("drive")), safety=_safety(t.table("safety")),
                   motion=_motion(t.table("motion")))
    t.done()
    return a


def _law(axis: Table, home: Path | None, name: str) -> tuple[str, dict[str, Any], str | None]:
    """``law = "DCARC1"``, or an ``[axes.<n>.law]`` table: ``name``, ``extensions_file`` and the
    law's gains (``arcdrive.service.law.gain_keys``), checked by building the law once."""
    default_file = str(home / f"{name}.extensions.toml") if home is not None else None
    if not isinstance(axis.data.get("law"), dict):
        return axis.choice("law", LAW_NAMES, default_of(AxisConfig, "law")), {}, default_file
    t = axis.table("law")
    law = t.choice("name", LAW_NAMES, default_of(LawTable, "name"))
    extensions_file = t.optional_text("extensions_file") or default_file
    gains = {k: v for k, v in t.data.items() if k not in declared(LawTable)}
    make_law(law, gains, where=t.where)           # every gain checked (name, type, range) now
    t._read.update(gains)
    t.done()
    return law, gains, extensions_file


def _drive(t: Table) -> DriveConfig:
    backend = t.choice("backend", tuple(BACKENDS), default_of(DriveConfig, "backend"))
    options = backend_class(backend).parse_options(t)     # the backend's own keys
    c = DriveConfig(backend=backend, **options,
                    faults=_faults(t.table("faults")) if "faults" in t.data else None)
    keys = {name: _backend_keys(name) for name in BACKENDS}
    for key in sorted(set(t.data) - t.read_keys):
        owners = [name for name, taken in keys.items() if key in taken]
        if owners:
            raise ConfigError(f"{t.key(key)} is a key of backend {' and '.join(map(repr, owners))}; "
                              f"backend {backend!r} takes: "
                              f"{', '.join(['backend', *keys[backend], 'faults'])}")
    t.done()
    return c


def _backend_keys(name: str) -> list[str]:
    """The keys backend ``name``'s own parser reads (run once over an empty table)."""
    probe = Table({}, "")
    backend_class(name).parse_options(probe)
    return sorted(probe.read_keys)


def _faults(t: Table) -> FaultPlan:
    """[axes.<n>.drive.faults]: probabilities in [0, 1], documented in drive/FAULTS.md."""
    c = FaultPlan(**read_numbers(t, FaultPlan))
    t.done()
    return c


def _safety(t: Table) -> SafetyConfig:
    if "watchdog_cycles" in t.data:
        k = key_of(SafetyConfig, "watchdog_s")
        raise ConfigError(f"{t.key('watchdog_cycles')} is no longer a key: the watchdog counts "
                          f"time; give watchdog_s (seconds in [{k.lo:g}, {k.hi:g}], default "
                          f"{default_of(SafetyConfig, 'watchdog_s'):g})")
    c = SafetyConfig(**read_numbers(t, SafetyConfig))
    if not c.stroke_min_m < c.stroke_max_m:
        raise ConfigError(f"{t.key('stroke_max_m')} = {c.stroke_max_m!r} must be above "
                          f"stroke_min_m = {c.stroke_min_m!r}")
    t.done()
    return c


def _motion(t: Table) -> MotionConfig:
    c = MotionConfig(**read_numbers(t, MotionConfig))
    t.done()
    return c


def _check_buses(cfg: DaemonConfig) -> None:
    # each CAN link produces its own SYNC, so two axes on one bus would step each other twice
    seen: dict[tuple, str] = {}
    for a in cfg.axes:
        if a.drive.backend != "can":
            continue
        bus = (a.drive.interface, a.drive.channel, a.drive.port)
        if bus in seen:
            raise ConfigError(
                f"axes.{a.name}.drive: bus {a.drive.interface}:{a.drive.channel} is already used by "
                f"axis {seen[bus]!r}; this build accepts one axis per CAN bus (give another channel)")
        seen[bus] = a.name
