"""Zenoh options for clients: arguments over environment over file; what a client never does."""
from __future__ import annotations

import json
import time

import numpy as np
import pytest
import rerun as rr

from arcdrive.clients.api.session import ZenohOptions, build_config
from arcdrive.clients.cli import main
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.messages import Estimates, Telemetry, TelemetrySample
from fake_daemon import PERIOD_S, theta_at


def test_arguments_over_environment_over_file(tmp_path):
    f = tmp_path / "z.json5"
    f.write_text('{ mode: "peer", connect: { endpoints: ["tcp/127.0.0.1:17000"] } }')
    env = {"ARCDRIVE_CONNECT": "tcp/127.0.0.1:17001, tcp/127.0.0.1:17002",
           "ARCDRIVE_ZENOH_CONFIG": str(f)}
    assert ZenohOptions.resolve(env=env).connect == ("tcp/127.0.0.1:17001", "tcp/127.0.0.1:17002")
    assert ZenohOptions.resolve(["tcp/127.0.0.1:17003"], env=env).connect == ("tcp/127.0.0.1:17003",)
    from_file = build_config(ZenohOptions.resolve(env={"ARCDRIVE_ZENOH_CONFIG": str(f)}))
    assert json.loads(from_file.get_json("connect/endpoints")) == ["tcp/127.0.0.1:17000"]
    assert json.loads(from_file.get_json("mode")) == "peer"  # the file's own mode is kept


def test_defaults_listen_nowhere_and_do_not_scout():
    config = build_config(ZenohOptions.resolve(env={}))
    assert json.loads(config.get_json("mode")) == "client"  # a client opens no port of its own
    assert json.loads(config.get_json("scouting/multicast/enabled")) is False
    assert json.loads(config.get_json("connect/endpoints")) == ["tcp/127.0.0.1:7447"]


def test_bad_config_file_and_mode_are_config_errors(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        build_config(ZenohOptions.resolve(config_file=tmp_path / "missing.json5", env={}))
    bad = tmp_path / "bad.json5"
    bad.write_text("{ mode: ")
    with pytest.raises(ConfigError, match="not valid"):
        build_config(ZenohOptions.resolve(config_file=bad, env={}))
    with pytest.raises(ConfigError, match="'client' or 'peer'"):
        ZenohOptions.resolve(mode="router", env={})


def test_status_through_a_zenoh_config_file(daemon, endpoint, tmp_path, capsys):
    f = tmp_path / "client.json5"
    f.write_text(json.dumps({"mode": "client", "scouting": {"multicast": {"enabled": False}},
                             "connect": {"endpoints": [endpoint]}}))
    assert main(["status", "--zenoh-config", str(f)]) == 0
    assert "state SWITCH_ON_DISABLED" in capsys.readouterr().out


def test_sink_keeps_up_with_a_2_5_khz_loop_with_margin(tmp_path):
    """send_columns per batch: at least 2 × 2500 samples/s on this machine, ripple included."""
    n = 100
    tel = [Telemetry(tuple(TelemetrySample(c, c * PERIOD_S, 1e-3 * c, 1e-3 * c, 0.0, 0.1, 0.0)
                           for c in range(50 * b, 50 * b + 50))) for b in range(n)]
    est = [Estimates(tel[2 * k + 1].samples[-1].t_s, theta_at(k)) for k in range(n // 2)]
    rec = rr.RecordingStream("arcdrive_bench")
    rec.save(tmp_path / "bench.rrd")
    try:
        sink = RerunSink(rec)
        start = time.perf_counter()
        for b in range(n):
            sink.telemetry([tel[b]])
            if b % 2:
                sink.estimates([est[b // 2]])
        sink.close()
        elapsed = time.perf_counter() - start
    finally:
        rec.disconnect()
    rate = 50 * n / elapsed
    assert rate > 5000, f"{rate:.0f} samples/s"
