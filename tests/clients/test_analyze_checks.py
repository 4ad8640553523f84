"""``arcdrive analyze`` refuses a wrong argument or file before it imports the analysis (numpy,
scipy, matplotlib took 6-23 s on a loaded machine), names the runs of a recording that a
daemon restart split, analyzes one with --segment, and says on its first line how much of the
record it used."""
from __future__ import annotations

import json
import resource
import subprocess
import sys

import numpy as np
import pytest

from arcdrive.clients.recording import datafile
from arcdrive.protocol.enums import SampleFlags as F
from cli_rig import cli_env

ERROR_WITHIN_S = 2.0
PROBE = """
import sys
from arcdrive.clients.cli import main
rc = main(sys.argv[1:])
heavy = sorted(m for m in ("scipy", "matplotlib", "numpy", "zenoh") if m in sys.modules)
print("rc", rc, "imported", ",".join(heavy) or "none")
"""


def _cpu_s() -> float:
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    return used.ru_utime + used.ru_stime


def _probe(*args: str) -> tuple[str, str, float]:
    """The last line of PROBE, stderr, and the CPU time the process took: the CPU time, not
    the wall time, which a machine shared with other work stretches (1.2-8 s seen here at a
    load of 13 on 2 cores for what takes 0.3 s alone)."""
    t0 = _cpu_s()
    done = subprocess.run([sys.executable, "-c", PROBE, "analyze", *args], capture_output=True,
                          text=True, timeout=120, env=cli_env(), stdin=subprocess.DEVNULL)
    return done.stdout.strip().splitlines()[-1], done.stderr, _cpu_s() - t0


def _telemetry(path, runs: list[tuple[int, int]], period_s: float = 0.001) -> None:
    """An arcdrive-record-like CSV: per run (rows, rows without a position at its start)."""
    lines = ["seq,cycle,t_s,y_d_m,y_m,e_m,u_v,p_m_s,flags"]
    for rows, blind in runs:
        for k in range(rows):
            t = k * period_s
            y = 0.0 if k < blind else 0.01 * np.sin(3 * t)
            flags = int(F.FEEDBACK_STALE | F.NO_POSITION) if k < blind else int(F.ENABLED)
            lines.append(f"{k // 50},{k},{t:.6f},{y:.9f},{y:.9f},0,{np.sin(3 * t):.9f},0,{flags}")
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("make, columns, says", [
    (lambda d: d / "notes.md", "time=t_s,position=y_m,input=u_v", "no reader for .md"),
    (lambda d: d / "missing.csv", "time=t_s,position=y_m,input=u_v", "cannot read it"),
    (lambda d: d, "time=t_s,position=y_m,input=u_v", "is a folder"),
    (None, "time=t_s,position=pos,input=u_v", "--columns position=pos: no such column"),
    (None, "time=t_s,position=y_m", "--columns lacks input"),
    (None, "time=t_s,position=y_m,input=u_v,speed=v", "--columns role 'speed' is not known"),
    ("two", "time=t_s,position=y_m,input=u_v", "holds 2 runs"),
])
def test_each_wrong_argument_or_file_is_refused_before_the_analysis_is_imported(
        tmp_path, make, columns, says):
    data = tmp_path / "run.csv"
    _telemetry(data, [(300, 0), (300, 10)] if make == "two" else [(300, 0)])
    if callable(make):
        data = make(tmp_path)
        if data.suffix == ".md":
            data.write_text("# notes\n")
    last, err, took_s = _probe(str(data), "--columns", columns)
    assert last.startswith("rc 2 ") and says in err, (last, err)
    assert "scipy" not in last and "matplotlib" not in last and "zenoh" not in last, last
    assert took_s < ERROR_WITHIN_S, f"the refusal took {took_s:.2f} s of CPU time"


def test_the_runs_of_a_restarted_recording_are_named_with_their_rows(tmp_path):
    data = tmp_path / "run.csv"
    _telemetry(data, [(300, 0), (250, 12), (220, 5)])
    info = datafile.inspect(data, datafile.column_names("time=t_s,position=y_m,input=u_v"))
    assert [(r.first_row, r.last_row, r.stale, r.no_position) for r in info.runs] == \
        [(1, 300, 0, 0), (301, 550, 12, 12), (551, 770, 5, 5)]
    assert info.runs[1].t_first_s == 0.0 and info.runs[1].t_last_s == pytest.approx(0.249)
    text = datafile.runs_text(info)
    assert "holds 3 runs" in text and "2 = rows 301..550, loop time 0.0000..0.2490 s" in text
    part = tmp_path / "part.csv"
    datafile.write_run(info, info.runs[1], part)
    lines = part.read_text().splitlines()
    assert len(lines) == 251 and lines[0].startswith("seq,") and lines[1].split(",")[2] == "0.000000"


def test_a_segment_is_analyzed_and_the_first_line_says_what_was_used(tmp_path):
    data = tmp_path / "run.csv"
    _telemetry(data, [(400, 0), (2400, 400)])
    cli = [sys.executable, "-m", "arcdrive.clients.cli", "analyze", str(data),
           "--columns", "time=t_s,position=y_m,input=u_v"]
    beyond = subprocess.run(cli + ["--segment", "3"], capture_output=True, text=True,
                            timeout=120, env=cli_env())
    assert beyond.returncode == 2 and "--segment 3: " in beyond.stderr and "1..2" in beyond.stderr
    done = subprocess.run(cli + ["--segment", "2", "--json"], capture_output=True, text=True,
                          timeout=300, env=cli_env())
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert doc["segment"] == 2
    # 400 of the 2400 rows had no position: left out, and said so
    assert doc["usage"].startswith("used ") and "400 of 2400 rows without a fresh position" in \
        doc["usage"] and "400 of them before the drive's first answer" in doc["usage"]
    text = subprocess.run(cli + ["--segment", "2"], capture_output=True, text=True, timeout=300,
                          env=cli_env())
    assert text.stdout.splitlines()[0] == doc["usage"]


def test_the_checks_hold_the_analysis_readers_facts():
    from arcdrive.clients.ident import recording

    assert datafile.READABLE == tuple(recording.LOADERS)
    assert (datafile.ROLES, datafile.REQUIRED) == (recording.ROLES, recording.REQUIRED)
    assert datafile.ARROW_MAGIC == recording.ARROW_STREAM_START


def test_the_stages_show_their_name_and_a_bar_on_a_terminal_and_nothing_in_a_pipe():
    import io

    from arcdrive.clients.stages import Stages

    shown = io.StringIO()
    with Stages(("loading the data", "fitting and tracing"), stream=shown, enabled=True) as st:
        st.begin("loading the data")
        st.begin("fitting and tracing")
    text = shown.getvalue()
    assert "loading the data" in text and "fitting and tracing" in text
    assert "stage 0/2" in text and "stage 1/2" in text and ("█" in text or "##" in text)
    piped = io.StringIO()                                  # not a terminal: nothing drawn
    with Stages(("loading the data",), stream=piped) as st:
        st.begin("loading the data")
    assert piped.getvalue() == ""
