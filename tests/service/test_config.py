"""The daemon config is validated at start; each error names the key, the value and what
would be accepted."""
from __future__ import annotations

from pathlib import Path

import pytest

from arcdrive.protocol.errors import ConfigError
from arcdrive.service.config import ClockMode, load_config
from arcdrive.twin.node.app import load_node_config

DEPLOY = Path(__file__).resolve().parents[2] / "deploy"


@pytest.mark.parametrize("data, words", [
    ({"axes": {"x": {"law": "LQR"}}}, ["axes.x.law", "'LQR'", "DCARC1"]),
    ({"axes": {"x": {"safety": {"u_limit_v": -1}}}}, ["axes.x.safety.u_limit_v", "-1", "(0.0, 100.0]"]),
    ({"axes": {"x": {"safety": {"watchdog_s": "2"}}}}, ["watchdog_s", "'2'"]),
    ({"axes": {"x": {"safety": {"watchdog_cycles": 3}}}}, ["watchdog_cycles", "no longer", "watchdog_s"]),
    ({"axes": {"x": {"drive": {"backend": "serial"}}}}, ["axes.x.drive.backend", "'serial'", "'can'"]),
    ({"axes": {"x": {"safety": {"stroke_min_m": 0.1, "stroke_max_m": 0.0}}}}, ["stroke_max_m", "0.0"]),
    ({"loop": {"clock": "fast"}, "axes": {"x": {}}}, ["loop.clock", "'fast'", "'lockstep'"]),
    ({"loop": {"period_s": 0.0}, "axes": {"x": {}}}, ["loop.period_s", "0.0", "[0.0001, 0.1]"]),
    ({"loop": {"perod_s": 0.001}, "axes": {"x": {}}}, ["loop.perod_s", "not a known key", "period_s"]),
    ({"axes": {}}, ["axes", "at least one"]),
    ({"axes": {"X Axis": {}}}, ["axes.X Axis", "a-z"]),
    ({"axes": {"x": {"drive": {"backend": "can"}}, "y": {"drive": {"backend": "can"}}}},
     ["axes.y.drive", "already used", "another channel"]),
    ({"stream": {"estimates_rate_hz": 50.0}, "axes": {"x": {}}}, ["estimates_rate_hz", "50.0", "[100.0"]),
])
def test_every_error_names_key_value_and_what_is_accepted(data, words):
    with pytest.raises(ConfigError) as err:
        load_config(data)
    for w in words:
        assert w in str(err.value), f"{w!r} missing from: {err.value}"


def test_a_file_that_is_not_toml_is_a_config_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[loop\nperiod_s = ")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad)
    with pytest.raises(ConfigError, match="readable"):
        load_config(tmp_path / "missing.toml")


def test_the_deployed_samples_load():
    cfg = load_config(DEPLOY / "axis-x.toml")
    assert cfg.loop.clock is ClockMode.REALTIME and cfg.loop.period_s == 0.0004
    assert [a.name for a in cfg.axes] == ["x"] and cfg.axes[0].drive.backend == "zenoh"
    params, effects, node = load_node_config(DEPLOY / "twin-x.toml")
    assert node.axis == "x" and node.transport == "zenoh"
    assert params.mass_v_per_m_s2 == 0.06


def test_the_shipped_real_time_settings_are_the_ones_every_composed_run_measures():
    """deploy/axis-x.toml and twin-x.toml ship what the demo, the soak and the benchmarks use
    (clients.compose.realtime_settings), so the measured figures are the shipped ones."""
    from arcdrive.clients.compose import realtime_settings
    cfg = load_config(DEPLOY / "axis-x.toml")
    shipped = {k: getattr(cfg.loop, k) for k in realtime_settings.LOOP}
    assert shipped == realtime_settings.LOOP
    _, _, node = load_node_config(DEPLOY / "twin-x.toml")
    assert node.fifo_priority == realtime_settings.TWIN_FIFO_PRIORITY
    assert node.cpu_latency_us == realtime_settings.TWIN_CPU_LATENCY_US == 0


def test_the_twin_node_table_is_validated_too():
    with pytest.raises(ConfigError, match="node.transport = 'usb'"):
        load_node_config({"node": {"transport": "usb"}})
    with pytest.raises(ConfigError, match="node.can.node_id = 300"):
        load_node_config({"node": {"can": {"node_id": 300}}})


def test_the_unit_file_is_a_notify_service_with_a_watchdog():
    unit = (DEPLOY / "arcdrive.service").read_text()
    assert "Type=notify" in unit and "WatchdogSec=" in unit and "arcdrive serve --config" in unit


def test_each_drive_backend_parses_its_own_keys_and_refuses_the_others():
    """The registry's backends each read their own [axes.<n>.drive] keys (drive.BACKENDS):
    a CAN key under a zenoh drive names the backend that takes it and what zenoh takes."""
    with pytest.raises(ConfigError, match=r"axes.x.drive.interface is a key of backend 'can'; "
                                          r"backend 'zenoh' takes: backend, faults"):
        load_config({"axes": {"x": {"drive": {"backend": "zenoh", "interface": "can0"}}}})
    cfg = load_config({"axes": {"x": {"drive": {"backend": "can", "channel": "can1", "node_id": 5}}}})
    d = cfg.axes[0].drive
    assert (d.backend, d.interface, d.channel, d.node_id) == ("can", "virtual", "can1", 5)
    with pytest.raises(ConfigError, match="node_id = 300"):
        load_config({"axes": {"x": {"drive": {"backend": "can", "node_id": 300}}}})


@pytest.mark.parametrize("value", [-1, 2_000_000, 0.5, True, "0"])
def test_the_cpu_latency_keys_refuse_what_is_not_a_latency_in_us(value):
    with pytest.raises(ConfigError, match="cpu_latency_us"):
        load_config({"loop": {"cpu_latency_us": value}, "axes": {"x": {}}})
    with pytest.raises(ConfigError, match=r"node.cpu_latency_us = .*\[0, 1000000\] us"):
        load_node_config({"node": {"cpu_latency_us": value}})


def test_split_every_must_leave_the_drive_a_command_before_it_runs_on_by_itself():
    """The drive runs on by itself after 10 ms without a command (SILENCE_S): an exchange
    period beyond half of that is refused by name; the default follows a long period down."""
    with pytest.raises(ConfigError, match=r"loop.split_every = 10 at loop.period_s = 0.001 .*"
                                          r"give at most 5"):
        load_config({"loop": {"period_s": 0.001, "split_every": 10}, "axes": {"x": {}}})
    assert load_config({"loop": {"period_s": 0.001, "split_every": 5},
                        "axes": {"x": {}}}).loop.split_every == 5
    assert load_config({"loop": {"period_s": 0.004}, "axes": {"x": {}}}).loop.split_every == 1
    assert load_config({"axes": {"x": {}}}).loop.split_every == 8
