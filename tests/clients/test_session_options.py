"""Zenoh options for clients: arguments over environment over file; what a client never does."""
from __future__ import annotations

import json

import pytest
import rerun as rr

from arcdrive.clients.api.session import ZenohOptions, build_config
from arcdrive.clients.cli import main
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.protocol.errors import ConfigError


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


def test_the_sink_logs_every_sample_and_estimate_of_a_batch_stream(tmp_path):
    """What the monitor's speed figure (``arcdrive bench``: monitor sink, a benchmark, not a
    timed test) is measured on: every sample and every θ̂ message reaches the .rrd."""
    from arcdrive.clients.compose.bench_monitor import batches, log_all
    tel, est = batches(20)
    rec = rr.RecordingStream("arcdrive_test")
    rec.save(tmp_path / "sink.rrd")
    try:
        sink = RerunSink(rec)
        log_all(sink, tel, est)
        sink.close()
    finally:
        rec.disconnect()
    assert sink.samples_taken == sink.points_logged == 20 * 50 and sink.batches_taken == 20
    assert sink.estimates_logged == 10
    assert sink.t_logged_s == tel[-1].samples[-1].t_s
    assert (tmp_path / "sink.rrd").stat().st_size > 20 * 50 * 8
