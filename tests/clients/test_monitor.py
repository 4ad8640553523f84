"""``arcdrive monitor --save``: a valid .rrd holding exactly the θ̂ series that were published."""
from __future__ import annotations

import dataclasses
import subprocess

import numpy as np
import pytest

from arcdrive.clients.monitor.ripple import RIPPLE_NAMES, ripple_force, ripple_regressor
from cli_rig import VENV_BIN, CliProcess, cli_env
from arcdrive.clients.recording import read_csv
from fake_daemon import PERIOD_S, FakeDaemon
from rrd_read import entities, scalar_series

RERUN = str(VENV_BIN / "rerun")


def test_monitor_saves_an_rrd_that_verifies_and_holds_the_estimates(daemon, endpoint, tmp_path):
    rrd = tmp_path / "monitor.rrd"
    with CliProcess("monitor", "--save", str(rrd), "--idle-timeout-s", "1",
                    "--connect", endpoint) as cli:
        daemon.wait_for_telemetry_subscriber(estimates=True)
        daemon.publish_batches(10, drop=frozenset({6}))
        assert cli.wait(60) == 0, cli.lines
    assert "monitored 450 samples in 9 batches, 5 estimates, 1 gaps" in cli.lines["stdout"][-1]
    assert any("telemetry: seq 6 missing" in line for line in cli.lines["stderr"])

    verify = subprocess.run([RERUN, "rrd", "verify", str(rrd)], capture_output=True, text=True,
                            timeout=60, env=cli_env(), stdin=subprocess.DEVNULL)
    assert verify.returncode == 0, verify.stderr

    series = scalar_series(rrd)
    published = [est for _, est in daemon.published_estimates]
    assert len(published) == 5
    t_pub = np.array([est.t_s for est in published])
    for i, entry in enumerate(published[0].theta):
        t, v = series[f"/theta/{entry.name}"]
        assert np.allclose(t, t_pub, rtol=0, atol=1e-9)
        expected = np.array([[e.theta[i].value, e.theta[i].min, e.theta[i].max] for e in published])
        assert np.array_equal(v, expected), entry.name

    t_e, e = series["/tracking/e"]
    kept = np.array([c for c in range(500) if not 300 <= c < 350])
    assert np.allclose(t_e, kept * PERIOD_S, rtol=0, atol=1e-9)
    assert e.shape == (450, 1)
    assert series["/position/y"][1].shape == (450, 2)
    assert series["/input/u"][1].shape == (450, 1)
    assert {"/ripple/curve/force", "/ripple/curve/axes", "/events"} <= entities(rrd)
    # Â_rᵀS_r(y) of every sample from the first Estimates on, each with the newest Â_r whose
    # t_s is not after the sample's, whatever order the two keys arrived in
    t_r, r = series["/ripple/at_y"]
    y_at = dict(zip(np.round(t_e, 9), series["/position/y"][1][:, 0]))
    assert np.allclose(t_r, t_e[t_e >= t_pub[0] - 1e-9], rtol=0, atol=1e-9)
    a_r = np.array([[e.value for e in est.theta if e.name in RIPPLE_NAMES] for est in published])
    k = np.searchsorted(t_pub, t_r + 1e-9, side="right") - 1
    y = np.array([y_at[round(t, 9)] for t in t_r])
    expected = np.einsum("ij,ij->i", ripple_regressor(y), a_r[k])
    assert np.allclose(r[:, 0], 1e3 * expected, rtol=0, atol=1e-12)  # logged in mV


def test_ripple_regressor_follows_the_paper_order():
    x = np.array([0.0, 0.015, 0.01])
    s = ripple_regressor(x)
    w = 2 * np.pi / 0.06
    assert np.allclose(s[1], [np.sin(w * 0.015), np.cos(w * 0.015), np.sin(3 * w * 0.015),
                              np.cos(3 * w * 0.015), np.sin(5 * w * 0.015), np.cos(5 * w * 0.015)])
    a = np.arange(1.0, 7.0)
    assert ripple_force(a, x) == pytest.approx(s @ a)
    assert RIPPLE_NAMES == ("A_r1s", "A_r1c", "A_r3s", "A_r3c", "A_r5s", "A_r5c")


def test_the_viewer_the_monitor_spawns_listens_on_loopback_only():
    """rerun's own spawn binds 0.0.0.0 (its server has no access control); ours binds
    127.0.0.1, and a viewer already on the port is used rather than a second one started."""
    import os
    import signal

    import psutil

    from arcdrive.clients.monitor.viewer import spawn_viewer
    from netports import free_port

    port = free_port()
    proc = spawn_viewer(port, extra=("--headless", "--renderer", "vulkan"))
    try:
        procs = [psutil.Process(proc.pid)] + psutil.Process(proc.pid).children(recursive=True)
        listening = {c.laddr.ip for p in procs for c in p.net_connections("inet")
                     if c.status == psutil.CONN_LISTEN and c.laddr.port == port}
        assert listening == {"127.0.0.1"}
        assert spawn_viewer(port) is None      # already there: streamed to, not started again
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(30)


def test_a_viewer_that_does_not_start_is_named_with_its_exit_code_and_what_it_printed():
    """The operator sees why: rerun's own message, not only that it did not start."""
    from arcdrive.clients.monitor.viewer import spawn_viewer
    from arcdrive.protocol.errors import ConfigError
    from netports import free_port

    port = free_port()
    with pytest.raises(ConfigError) as err:
        spawn_viewer(port, extra=("--no-such-option",))
    text = str(err.value)
    assert f"did not start on port {port} (it exited with " in text
    assert "--no-such-option" in text          # rerun's own words about it


class PeakyDaemon(FakeDaemon):
    """The fake daemon with a tracking error that moves and peaks, so that a decimated log
    that lost a peak or an average that flattened one would show."""

    def _sample(self):
        s = super()._sample()
        c = s.cycle
        e = 1e-6 * np.sin(0.05 * c) + (3e-6 * (1 + (c // 250) % 4) if c % 250 == 117 else 0.0)
        return dataclasses.replace(s, e_m=e)


def test_monitor_save_holds_every_row_that_record_wrote_over_the_same_run(port, tmp_path):
    """``monitor --save`` and ``record`` side by side on one run: the .rrd covers the record
    from its first row to its last, every 100 ms of it with the same min and max of e, and
    the summary counts each sample, saying how many it did not log as points."""
    endpoint, rrd, csv = f"tcp/127.0.0.1:{port}", tmp_path / "run.rrd", tmp_path / "run.csv"
    with PeakyDaemon(port) as daemon, \
            CliProcess("monitor", "--save", str(rrd), "--idle-timeout-s", "3", "--connect", endpoint) as mon:
        daemon.wait_for_telemetry_subscriber(30.0, estimates=True)   # the monitor's (a process start)
        with CliProcess("record", "--out", str(csv), "--progress", "--idle-timeout-s", "3",
                        "--connect", endpoint) as rec:
            before = 0
            for before in range(1, 600):              # until the recorder has a batch on disk
                daemon.publish_batches(1)
                try:
                    rec.wait_line("on disk", timeout_s=0.2)
                    break
                except AssertionError:
                    continue
            daemon.publish_batches(600)               # 30,000 samples, 12 s of loop time
            rec.wait_line(f"batch seq {before + 599} on disk", timeout_s=120)
            rec.proc.terminate()                      # SIGTERM, by pid: the record is whole
            assert rec.wait(60) == 0, rec.lines
        assert mon.wait(120) == 0, mon.lines
    rows = read_csv(csv)
    n, total = len(rows["t_s"]), (before + 600) * 50
    summary = mon.lines["stdout"][-1]
    assert n >= 600 * 50 and f"monitored {total} samples in {before + 600} batches" in summary, summary
    assert f"0 gaps, loop time 0.000-{(total - 1) * PERIOD_S:.3f} s" in summary, summary
    t, e = scalar_series(rrd)["/tracking/e"]
    assert t[0] == pytest.approx(0.0, abs=1e-9) and t[-1] == pytest.approx(rows["t_s"][-1], abs=1e-9)
    e_rec = rows["e_m"] * 1e6
    assert np.max(np.abs(e[:, 0])) == pytest.approx(np.max(np.abs(e_rec)), abs=1e-6)   # the peak
    # every 100 ms the record holds whole: the same min and max of e in the .rrd
    window = np.round(rows["t_s"] * 1e9).astype(np.int64) // 100_000_000
    window_rrd = np.round(t * 1e9).astype(np.int64) // 100_000_000
    whole = sorted(set(window))[1:]
    assert len(whole) >= 119 and set(whole) <= set(window_rrd)
    for w in whole:
        assert e[window_rrd == w, 0].max() == pytest.approx(e_rec[window == w].max(), abs=1e-6), w
        assert e[window_rrd == w, 0].min() == pytest.approx(e_rec[window == w].min(), abs=1e-6), w
    not_logged = total - len(t)
    assert ("every sample logged" in summary) == (not_logged == 0), summary
    if not_logged:
        assert f"{not_logged} samples not logged as points" in summary, summary
