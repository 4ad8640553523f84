"""Parse and validate a daemon config (TOML file or dict). Every error is a ConfigError naming
the key, the value and what is accepted; unknown keys are errors."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from arcdrive.protocol import keys
from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime.zenoh_settings import check_exposure, zenoh_settings
from arcdrive.runtime.table import Table
from arcdrive.service.config.schema import (
    AxisConfig, ClockMode, DaemonConfig, DriveConfig, LoopConfig, MotionConfig, SafetyConfig,
    StreamConfig, ZenohConfig)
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
                       zenoh=_zenoh(top.table("zenoh")), stream=_stream(top.table("stream")))
    top.done()
    _check_buses(cfg)
    return cfg


def _loop(t: Table) -> LoopConfig:
    clock = t.choice("clock", [m.value for m in ClockMode], "realtime")
    c = LoopConfig(period_s=t.real("period_s", 0.4e-3, lo=1e-4, hi=0.1),
                   clock=ClockMode(clock),
                   lockstep_timeout_s=t.real("lockstep_timeout_s", 0.05, lo=0.0, hi=10.0, lo_open=True),
                   cpu=t.optional_int("cpu", lo=0, hi=1023),
                   fifo_priority=t.optional_int("fifo_priority", lo=1, hi=99),
                   process_fifo_priority=t.optional_int("process_fifo_priority", lo=1, hi=99),
                   spin_s=t.real("spin_s", 0.0, lo=0.0, hi=0.01),
                   cpu_latency_us=t.optional_int("cpu_latency_us", lo=0, hi=1_000_000),
                   gil_switch_s=t.real("gil_switch_s", 1e-4, lo=1e-6, hi=0.1))
    t.done()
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
                    connect_timeout_s=t.real("connect_timeout_s", 5.0, lo=0.0, hi=3600.0, lo_open=True),
                    allow_insecure=t.boolean("allow_insecure", False))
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
    c = StreamConfig(telemetry_batch=t.integer("telemetry_batch", 50, lo=1, hi=250),
                     estimates_rate_hz=t.real("estimates_rate_hz", 100.0, lo=100.0, hi=10000.0),
                     status_rate_hz=t.real("status_rate_hz", 10.0, lo=0.1, hi=1000.0),
                     queue_size=t.integer("queue_size", 1024, lo=8, hi=1_000_000))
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
                   record_rotate_mb=t.real("record_rotate_mb", 256.0, lo=1.0, hi=1e6),
                   record_keep=t.integer("record_keep", 20, lo=1, hi=100000),
                   record_required=t.boolean("record_required", False),
                   drive=_drive(t.table("drive")), safety=_safety(t.table("safety")),
                   motion=_motion(t.table("motion")))
    t.done()
    return a


def _law(axis: Table, home: Path | None, name: str) -> tuple[str, dict[str, Any], str | None]:
    """``law = "DCARC1"``, or an ``[axes.<n>.law]`` table: ``name``, ``extensions_file`` and the
    law's gains (``arcdrive.service.law.gain_keys``), checked by building the law once."""
    default_file = str(home / f"{name}.extensions.toml") if home is not None else None
    if not isinstance(axis.data.get("law"), dict):
        return axis.choice("law", LAW_NAMES, "DCARC1"), {}, default_file
    t = axis.table("law")
    law = t.choice("name", LAW_NAMES, "DCARC1")
    extensions_file = t.optional_text("extensions_file") or default_file
    gains = {k: v for k, v in t.data.items() if k not in ("name", "extensions_file")}
    make_law(law, gains, where=t.where)           # every gain checked (name, type, range) now
    t._read.update(gains)
    t.done()
    return law, gains, extensions_file


def _drive(t: Table) -> DriveConfig:
    backend = t.choice("backend", tuple(BACKENDS), "inprocess")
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
    p = {k: t.real(k, 0.0, lo=0.0, hi=1.0) for k in
         ("loss_p", "duplicate_p", "reorder_p", "corrupt_p", "command_loss_p")}
    c = FaultPlan(delay_cycles=t.integer("delay_cycles", 0, lo=0, hi=1000),
                  seed=t.integer("seed", 0, lo=0, hi=2**63 - 1),
                  max_consecutive_loss=t.integer("max_consecutive_loss", 0, lo=0, hi=10000), **p)
    t.done()
    return c


def _safety(t: Table) -> SafetyConfig:
    if "watchdog_cycles" in t.data:
        raise ConfigError(f"{t.key('watchdog_cycles')} is no longer a key: the watchdog counts "
                          "time; give watchdog_s (seconds in [0.001, 10], default 0.05)")
    lo = t.real("stroke_min_m", -0.19, lo=-10.0, hi=10.0)
    hi = t.real("stroke_max_m", 0.19, lo=-10.0, hi=10.0)
    if not lo < hi:
        raise ConfigError(f"{t.key('stroke_max_m')} = {hi!r} must be above stroke_min_m = {lo!r}")
    c = SafetyConfig(stroke_min_m=lo, stroke_max_m=hi,
                     u_limit_v=t.real("u_limit_v", 10.0, lo=0.0, hi=100.0, lo_open=True),
                     watchdog_s=t.real("watchdog_s", 0.05, lo=1e-3, hi=10.0),
                     tracking_error_max_m=t.real("tracking_error_max_m", 1e-3, lo=0.0, hi=1.0,
                                                 lo_open=True),
                     v_max_m_s=t.real("v_max_m_s", 2.0, lo=0.0, hi=100.0, lo_open=True),
                     a_max_m_s2=t.real("a_max_m_s2", 50.0, lo=0.0, hi=1e4, lo_open=True),
                     omega_max_rad_s=t.real("omega_max_rad_s", 200.0, lo=0.0, hi=7854.0, lo_open=True),
                     stop_decel_m_s2=t.real("stop_decel_m_s2", 5.0, lo=0.0, hi=1e4, lo_open=True))
    t.done()
    return c


def _motion(t: Table) -> MotionConfig:
    c = MotionConfig(sine_ramp_s=t.real("sine_ramp_s", 1.0, lo=0.0, hi=100.0),
                     start_tolerance_m=t.real("start_tolerance_m", 1e-3, lo=0.0, hi=1.0))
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
