"""What a person reads: each class of operator message names what was wrong and what is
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
             "positional argument", "Errno", "codec", "float64", "column index", "()")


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


def test_a_duplicate_drive_fault_says_how_to_clear_it():
    from arcdrive.service.daemon.ownership import Ownership
    fault = Ownership._fault(_Owned(), "x")
    assert fault.text.endswith("Stop all but one, then: arcdrive control clear-fault")


class _Owned:
    """What Ownership._fault reads: the drives holding each axis."""
    def __init__(self):
        import threading
        self._lock = threading.Lock()
        self._drives = {"x": {"a/1", "b/2"}}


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


def test_status_text_reads_units_as_a_person_does_and_says_how_to_clear_a_fault():
    from arcdrive.clients.commands.status import text_lines
    from arcdrive.protocol.enums import ControlLaw, DriveState
    from arcdrive.protocol.messages import ConfigEntry, ConfigReply, Estimates, LoopStats, Status
    from arcdrive.protocol.messages import ThetaEntry
    from arcdrive.service.config import load_config
    from arcdrive.service.daemon.query import config_entries

    cfg = load_config({"loop": {"cpu_latency_us": 0},
                       "axes": {"x": {"drive": {"backend": "inprocess"}}}})
    config = ConfigReply(config_entries(cfg, cfg.axes[0]) + (ConfigEntry("count.query_answered", 5, ""),))
    status = Status(1.0, DriveState.FAULT, Fault.FEEDBACK_WATCHDOG, ControlLaw.DCARC1,
                    LoopStats(0.0004, 0.0005, 0, 0, 2500))
    est = Estimates(1.0, (ThetaEntry("M", "V*s^2/m", 0.05, 0.01, 0.1),))
    text = "\n".join(text_lines(status, config, est))
    assert "faults FEEDBACK_WATCHDOG (once the cause is gone: arcdrive control clear-fault)" in text
    assert "safety.a_max_m_s2 = 50 m/s²" in text and "safety.omega_max_rad_s = 200 rad/s" in text
    assert "loop.cpu_latency_us = 0 µs" in text and "count.query_answered = 5\n" in text + "\n"
    assert "θ̂ M        = +0.05 V·s²/m" in text
    assert "^" not in text and "*" not in text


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


def _every_parser():
    """(command line, parser) for every command and subcommand of ``arcdrive``."""
    import argparse
    from arcdrive.clients.cli import COMMANDS, build_parser

    def walk(words, parser):
        yield words, parser
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, child in action.choices.items():
                    yield from walk(words + [name], child)

    for name in COMMANDS:
        parser = build_parser([name])
        command = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        yield from walk([name], command.choices[name])


def test_every_command_and_subcommand_says_what_it_does_in_plain_text():
    seen = []
    for words, parser in _every_parser():
        text = parser.format_help()
        body = text.split("\n\n", 1)[1]
        assert not body.startswith(("options:", "positional arguments:")), \
            f"arcdrive {' '.join(words)} --help has no description"
        assert "``" not in text, f"arcdrive {' '.join(words)} --help shows markup"
        for source in (".py", "arcdrive.clients", "arcdrive.twin", "arcdrive.service"):
            assert source not in text, f"arcdrive {' '.join(words)} --help sends the reader to {source}"
        seen.append(" ".join(words))
    assert {"experiment paper", "experiment close-loop", "move sine", "move p2p"} <= set(seen)


def test_the_effect_help_lists_each_kind_with_its_keys():
    import dataclasses
    from arcdrive.twin.config import EFFECT_KINDS
    text = _run("experiment", "close-loop", "--help").stdout
    rows = {line.split()[0]: line.split()[1:] for line in text.split("their keys", 1)[1].splitlines()[1:]
            if line.strip()}
    assert set(rows) == set(EFFECT_KINDS)
    for kind, cls in EFFECT_KINDS.items():
        required = {f.name for f in dataclasses.fields(cls) if f.default is dataclasses.MISSING}
        optional = {f.name for f in dataclasses.fields(cls)} - required
        assert set(rows[kind]) == required | {f"[{k}]" for k in optional}, kind


@pytest.mark.parametrize("argv, says", [
    (["demo", "--sine-duration-s", "-1"], "argument --sine-duration-s: '-1' is not accepted; a number > 0"),
    (["experiment", "paper", "--sine-duration-s", "0"], "argument --sine-duration-s: '0' is not"),
    (["experiment", "close-loop", "--duration-s", "nan"], "argument --duration-s: 'nan' is not accepted; a finite"),
    (["status", "--timeout-s", "-1"], "argument --timeout-s: '-1' is not accepted; a number > 0"),
    (["record", "--out", "x.csv", "--samples", "2.5"], "argument --samples: '2.5' is not accepted; a whole number"),
    (["monitor", "--save", "x.rrd", "--duration-s", "0"], "argument --duration-s: '0' is not accepted"),
    (["move", "sine", "--omega-rad-s", "inf"], "argument --omega-rad-s: 'inf' is not accepted; a finite"),
    (["soak", "--duration-s", "-3"], "argument --duration-s: '-3' is not accepted"),
])
def test_a_bad_number_is_refused_naming_its_option_before_anything_starts(capsys, argv, says):
    with pytest.raises(SystemExit) as done:
        main(argv)
    err = capsys.readouterr().err
    assert done.value.code == 2 and says in err, err
    _clean(err)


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


@pytest.mark.parametrize("option, target, says", [
    ("--report", "/proc/arcdrive-report", "--report /proc/arcdrive-report: cannot write there"),
    ("--twin-out", "{d}", "is a folder; accepted: a file name in an existing folder"),
    ("--twin-out", "{d}/no/twin.toml", "no does not exist; accepted: a file name in an existing folder"),
    ("--twin-out", "{d}/r.csv/twin.toml", "r.csv is a file; accepted: a file name in an existing folder"),
    ("--twin-out", "/proc/twin.toml", "--twin-out /proc/twin.toml: cannot write there"),
])
def test_analyze_outputs_are_checked_by_trying_them_before_the_analysis(tmp_path, capsys, option,
                                                                        target, says):
    data = _recording(tmp_path / "r.csv")
    rc = main(["analyze", data, "--columns", "time=t_s,position=y_m,input=u_v", option,
               target.format(d=tmp_path)])
    out = capsys.readouterr()
    assert rc == 2 and says in out.err, out.err
    assert out.out == ""  # refused before the analysis printed anything
    _clean(out.err)


@pytest.mark.parametrize("name, content, says", [
    ("missing.csv", None, "missing.csv: cannot read it (No such file or directory)"),
    ("empty.csv", b"", "empty.csv: the file is empty; accepted: a CSV file with a header line"),
    ("binary.csv", b"t_s,\xff\xfe\n", "binary.csv: not a text file (byte 0xff at offset 4 is not UTF-8)"),
    ("word.csv", b"t_s,y_m,u_v\n0,1,2\n0.001,1,x\n", "word.csv: line 3, column u_v: 'x' is not a number"),
    ("ragged.csv", b"t_s,y_m,u_v\n0,1,2\n0.001,1\n", "ragged.csv: line 3 has 2 values, the header 3"),
    ("folder.csv", "dir", "folder.csv: is a folder; accepted: a CSV file"),
    ("missing.arrow", None, "missing.arrow: cannot read it (No such file or directory)"),
    ("empty.arrow", b"", "empty.arrow: the file is empty"),
    ("text.arrow", b"t_s,y_m,u_v\n", "text.arrow: not an Arrow IPC stream; accepted: a daemon recording"),
])
def test_a_recording_that_cannot_be_read_says_why_in_plain_words(tmp_path, capsys, name, content, says):
    path = tmp_path / name
    if content == "dir":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    rc = main(["analyze", str(path), "--columns", "time=t_s,position=y_m,input=u_v"])
    err = capsys.readouterr().err
    assert rc == 2 and says in err, err
    _clean(err)


def test_the_analysis_prints_units_as_a_person_reads_them(tmp_path, capsys):
    assert main(["analyze", _recording(tmp_path / "r.csv"), "--columns", "time=t_s,position=y_m,input=u_v"]) == 0
    out = capsys.readouterr().out
    assert "V·s²/m" in out and "^" not in out and "*" not in out   # θ_M as the monitor prints it


def test_a_header_only_csv_says_it_is_too_short_without_a_numpy_warning(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("t_s,y_m,u_v\n")
    out = _run("analyze", str(empty), "--columns", "time=t_s,position=y_m,input=u_v")
    assert out.returncode == 2 and "0 samples is too short to analyse; need at least 200" in out.stderr
    assert "Warning" not in out.stderr and "loadtxt" not in out.stderr
    _clean(out.stderr)


def test_a_failed_connection_reads_without_rust_internals():
    from arcdrive.runtime.zenoh_settings import error_text
    raw = ("Unable to connect to any of [Single(tcp/127.0.0.1:1)]. Timeout! at /root/.cargo/git/"
           "checkouts/zenoh-9c5/cc8/zenoh/src/net/runtime/orchestrator.rs:388.")
    assert error_text(Exception(raw)) == "Unable to connect to any of tcp/127.0.0.1:1. Timeout"
    out = _run("status", "--connect", "tcp/127.0.0.1:1")  # nothing listens on port 1
    assert out.returncode == 2 and "cannot reach a zenoh peer at tcp/127.0.0.1:1" in out.stderr
    assert "--connect tcp/HOST:PORT" in out.stderr
    _clean(out.stderr)
    assert "Single(" not in out.stderr
