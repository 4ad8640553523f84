"""What a person reads: each message class of issue 12 names what was wrong and what is
accepted, with no traceback and no Python or Rust internals (``<Fault.X: 1>``, ``__init__``,
source paths, numpy warnings)."""
from __future__ import annotations

import subprocess

import pytest

from arcdrive.clients.cli import main
from arcdrive.clients.compose.demo_summary import loop_text
from arcdrive.clients.units import duration_text
from arcdrive.protocol.enums import Fault, fault_names
from cli_rig import ARCDRIVE, cli_env

INTERNALS = ("Traceback", "__init__", "<Fault", ".rs:", "site-packages", "RuntimeWarning",
             "positional argument")


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([ARCDRIVE, *args], capture_output=True, text=True, timeout=120,
                          env=cli_env(), stdin=subprocess.DEVNULL)


def _clean(text: str) -> None:
    leaked = [w for w in INTERNALS if w in text]
    assert not leaked, f"{leaked} in: {text}"


def test_faults_are_named_not_reprs():
    assert fault_names(Fault.FEEDBACK_WATCHDOG | Fault.DRIVE_FAULT) == "FEEDBACK_WATCHDOG, DRIVE_FAULT"
    assert fault_names(Fault.NONE) == "none"
    assert fault_names(1 << 30) == "unknown bits 0x40000000"


def test_loop_figures_read_in_their_own_units():
    assert duration_text(0.000641) == "641 µs" and duration_text(0.500708) == "501 ms"
    text = loop_text({"cycles": 10, "period_s": 0.000641, "jitter_s": 0.500708, "overruns": 0,
                      "missed_feedback": 0}, "lockstep")
    assert "641 µs" in text and "501 ms" in text and "lockstep" in text and "0.5 s" not in text


def test_config_units_take_the_longest_suffix():
    from arcdrive.service.daemon.query import config_entries
    cfg = _default_config()
    entries = {e.key: e.unit for e in config_entries(cfg, cfg.axes[0])}
    assert entries["safety.omega_max_rad_s"] == "rad/s"
    assert entries["loop.period_s"] == "s"


def _default_config():
    from arcdrive.service.config import load_config
    return load_config({"axes": {"x": {"drive": {"backend": "inprocess"}}}})


def test_an_effect_without_its_amplitude_names_the_missing_key(capsys):
    rc = main(["experiment", "close-loop", "--effect", "position_periodic:period_m=0.02",
               "--duration-s", "0.5"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "missing key(s) ['amplitude_v']" in err and "optional: ['phase_rad']" in err
    _clean(err)


def test_help_names_the_real_keys_every_kind_and_the_exit_codes():
    text = _run("experiment", "close-loop", "--help").stdout
    assert "amplitude_v" in text and "amplitude_V" not in text and "position_spring" in text
    move = _run("move", "p2p", "--help").stdout
    assert "exit codes: 0 done" in move and "arcdrive.clients" not in move
    assert _run("--version").stdout.startswith("arcdrive ")
    for command in ("serve", "twin", "demo", "bench", "soak", "router", "experiment"):
        out = _run(command, "--help").stdout
        body = out.split("\n\n", 1)[1]
        assert not body.startswith("options:"), f"{command} --help has no description"


def _recording(path):
    import numpy as np
    t = np.arange(0.0, 2.0, 0.001)
    np.savetxt(path, np.c_[t, 0.01 * np.sin(3 * t - 0.3), np.sin(3 * t)], delimiter=",",
               header="t_s,y_m,u_v", comments="")
    return str(path)


@pytest.mark.parametrize("make_target, says", [
    (lambda d: (d / "a_file").write_text("x") and d / "a_file", "is a file; accepted: a folder"),
    (lambda d: (d / "f").write_text("x") and d / "f" / "sub", "cannot be made under"),
])
def test_analyze_report_onto_a_file_is_refused_before_the_analysis(tmp_path, make_target, says):
    target = make_target(tmp_path)
    out = _run("analyze", _recording(tmp_path / "r.csv"), "--columns", "time=t_s,position=y_m,input=u_v",
               "--report", str(target))
    assert out.returncode == 2 and says in out.stderr, out.stderr
    assert "relative error" not in out.stdout  # refused first, not after the work
    _clean(out.stdout + out.stderr)


def test_a_header_only_csv_says_it_is_too_short_without_a_numpy_warning(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("t_s,y_m,u_v\n")
    out = _run("analyze", str(empty), "--columns", "time=t_s,position=y_m,input=u_v")
    assert out.returncode == 2 and "0 samples is too short to analyse; need at least 200" in out.stderr
    assert "Warning" not in out.stderr and "loadtxt" not in out.stderr
    _clean(out.stderr)


def test_a_failed_connection_reads_without_rust_internals():
    from arcdrive.protocol.runtime.zenoh_settings import error_text
    raw = ("Unable to connect to any of [Single(tcp/127.0.0.1:1)]. Timeout! at /root/.cargo/git/"
           "checkouts/zenoh-9c5/cc8/zenoh/src/net/runtime/orchestrator.rs:388.")
    assert error_text(Exception(raw)) == "Unable to connect to any of tcp/127.0.0.1:1. Timeout"
    out = _run("status", "--connect", "tcp/127.0.0.1:1")  # nothing listens on port 1
    assert out.returncode == 2 and "cannot reach a zenoh peer at tcp/127.0.0.1:1" in out.stderr
    assert "--connect tcp/HOST:PORT" in out.stderr
    _clean(out.stderr)
    assert "Single(" not in out.stderr
