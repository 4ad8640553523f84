"""The README's "Using it as a service" block, run exactly as written: the shipped configs,
real time, every command a process. Lines ending in ``&`` run in the background (the twin and
the daemon are waited for until they say they are ready, as a person would); ``wait %k`` waits
for the k-th background job, ``kill %k && wait %k`` ends it (SIGTERM) and waits for its exit;
``mkdir -p DIR`` makes the folder. Every foreground step must exit 0, and the daemon must raise
no fault from start to stop. The block is run twice in a row in one folder, as a person would
run it again (it ends where it began: the axis at 0, the daemon and twin stopped), and every
file it leaves there must be one the repository's .gitignore ignores."""
from __future__ import annotations

import json
import re
import shlex
import signal
import subprocess
import time
from pathlib import Path

import pytest

from arcdrive.clients.recording import summary_path
from arcdrive.service.streaming.recording_files import read_recording, recordings
from cli_rig import CliProcess, shipped_deploy as _deploy_on
from host_watch import HostWatch, blame_host

ROOT = Path(__file__).resolve().parents[2]
READY = {"twin": ("twin x ready", "stderr"), "serve": ('"msg": "ready"', "stderr")}


def readme_block() -> list[str]:
    text = (ROOT / "README.md").read_text()
    section = text.split("## Using it as a service", 1)[1]
    block = section.split("```sh\n", 1)[1].split("```", 1)[0]
    return [line.split("  #", 1)[0].rstrip() for line in block.splitlines() if line.strip()]


def test_the_block_is_what_this_test_runs():
    lines = readme_block()
    assert lines[0] == "mkdir -p out"
    assert lines[1].startswith("arcdrive serve --config deploy/axis-x.toml")
    assert any(ln.startswith("arcdrive analyze out/run.csv") for ln in lines)
    assert all(ln.startswith(("arcdrive ", "wait ", "kill ", "mkdir -p ")) for ln in lines)
    assert lines[-2:] == ["kill %1 && wait %1", "kill %2 && wait %2"]   # the daemon, then the twin


def _left_unignored(folder: Path) -> list[str]:
    """Files the block left in ``folder`` (not the copied deploy/) that git would show."""
    left = [str(f.relative_to(folder)) for f in folder.rglob("*")
            if f.is_file() and not f.relative_to(folder).parts[0] == "deploy"]
    if not left:
        return []
    shown = subprocess.run(["git", "-C", str(ROOT), "check-ignore", "--no-index",
                            "--verbose", "--non-matching", "--stdin"], input="\n".join(left),
                           capture_output=True, text=True, timeout=60)
    return [ln.split("\t", 1)[1] for ln in shown.stdout.splitlines() if ln.startswith("::")]


def test_what_the_block_leaves_is_ignored_and_a_stray_file_is_not(tmp_path):
    (tmp_path / "out" / "analysis").mkdir(parents=True)
    for name in ("out/run.csv", "out/run.rrd", "out/analysis/summary.md", "x.extensions.toml",
                 "recordings/x-1.arrow"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("x")
    assert _left_unignored(tmp_path) == []
    (tmp_path / "run.csv").write_text("x")
    assert _left_unignored(tmp_path) == ["run.csv"]


def test_a_record_with_a_gap_or_short_of_its_run_is_not_whole(tmp_path):
    out = tmp_path / "run.csv"
    whole = {"samples": 49950, "batches": 999, "loop_duration_s": 19.98, "wall_s": 20.3,
             "ended_by": "duration", "gaps": [], "discontinuities": []}
    for change, why in (({}, None),
                        ({"gaps": [{"first_seq": 9, "last_seq": 9, "batches": 1,
                                    "samples": 50}]}, "not whole"),
                        ({"ended_by": "interrupt"}, "not whole"),
                        ({"loop_duration_s": 1.2}, "short")):
        summary_path(out).write_text(json.dumps(whole | change))
        if why is None:
            _the_record_is_whole(out)
        else:
            with pytest.raises(AssertionError, match=why):
                _the_record_is_whole(out)


@pytest.mark.slow
def test_the_readme_service_sequence_runs_as_written_in_real_time(tmp_path, port):
    """A step that fails while the host stopped the virtual CPUs for 5 ms or more is an
    expected failure naming those stalls (tests/host_watch.py); any other failure fails."""
    with HostWatch() as host:
        step = [0.0, float("inf")]                     # the running step's monotonic window
        try:
            for _ in range(2):                         # again, as written: it ended where it began
                _run_the_block(tmp_path, port, step)
            assert _left_unignored(tmp_path) == [], "the block left files git shows"
        except AssertionError as err:
            blame_host(host, err, *step)
            raise


def _the_record_is_whole(out: Path) -> None:
    """The client's recording holds the loop's telemetry of its whole run, with no gap: a
    record short of it (one with under 100 moving samples in a 20 s run.csv, which
    `analyze` would reject later) fails here, with the recorder's own summary, and not later
    as a bad analysis."""
    summary = json.loads(summary_path(out).read_text())
    brief = {k: summary[k] for k in ("samples", "batches", "loop_duration_s", "wall_s",
                                     "ended_by", "gaps", "discontinuities")}
    assert summary["ended_by"] == "duration" and not summary["gaps"] \
        and not summary["discontinuities"], f"run.csv is not whole: {brief}"
    assert summary["loop_duration_s"] >= 0.9 * summary["wall_s"], f"run.csv is short: {brief}"


def _run_the_block(tmp_path, port, step):
    env = _deploy_on(tmp_path, port) if not (tmp_path / "deploy").exists() else \
        {"ARCDRIVE_CONNECT": f"tcp/127.0.0.1:{port}"}
    jobs: list[CliProcess] = []
    started: dict[int, float] = {}                   # a background job's start, by index
    outputs = []
    try:
        for line in readme_block():
            step[:] = [time.monotonic(), float("inf")]
            if line.startswith("mkdir -p "):
                (tmp_path / line.split()[-1]).mkdir(parents=True, exist_ok=True)
                continue
            if line.startswith("kill "):
                k = int(re.findall(r"%(\d+)", line)[0])
                job = jobs[k - 1]
                job.proc.send_signal(signal.SIGTERM)
                assert job.wait(30) == 0, (job.args, job.lines["stderr"][-5:])
                continue
            if line.startswith("wait "):
                for k in re.findall(r"%(\d+)", line):
                    job = jobs[int(k) - 1]
                    step[0] = started[int(k) - 1]    # the job ran since it was started
                    assert job.wait(60) == 0, (job.args, job.lines)
                    if job.args[0] == "record":
                        _the_record_is_whole(tmp_path / job.args[job.args.index("--out") + 1])
                continue
            background = line.endswith("&")
            args = shlex.split(line.rstrip("&"))[1:]
            proc = CliProcess(*args, cwd=tmp_path, env=env).__enter__()
            if background:
                started[len(jobs)] = step[0]
                jobs.append(proc)
                if args[0] in READY:
                    proc.wait_line(*READY[args[0]][:1], timeout_s=30, stream=READY[args[0]][1])
                continue
            rc = proc.wait(120)
            step[1] = time.monotonic()
            outputs.append((line, rc, proc.lines))
            proc.__exit__(None, None, None)
            assert rc == 0, (line, proc.lines)
        step[:] = [1.0, 0.0]                         # what the steps left: never the host's
        # what the steps left: the client's recording, the .rrd, the analysis, the daemon's own
        assert (tmp_path / "out" / "run.csv").stat().st_size > 0
        assert (tmp_path / "out" / "run.rrd").exists()
        assert any((tmp_path / "out" / "analysis").iterdir())
        own = recordings(tmp_path / "recordings" / "x.arrow")[-1]
        assert len(read_recording(own)["cycle"]) > 2500 * 10
        assert all(j.proc.poll() is not None for j in jobs), "the block left a process running"
        status = next(o for ln, _, o in outputs if ln.startswith("arcdrive status"))
        out = json.loads("\n".join(status["stdout"]))
        assert out["estimates"]["theta"]
        # a fault in the status was raised in any step before it: the same window as the
        # daemon's fault log below (the whole run), so one fault is judged one way wherever
        # it shows first
        step[:] = [0.0, float("inf")]
        assert out["status"]["state"] == "OPERATION_ENABLED" and not out["status"]["faults"], \
            out["status"]                              # which fault, when the state is FAULT
    finally:
        serve = next((j for j in jobs if j.args[0] == "serve"), None)
        for job in ([serve] if serve else []) + [j for j in jobs if j is not serve]:
            if job.proc.poll() is None:
                job.proc.send_signal(signal.SIGTERM)     # the daemon first: its safe stop
                job.wait(20)
            job.__exit__(None, None, None)
    logs = [json.loads(ln) for ln in serve.lines["stderr"] if ln.startswith("{")]
    faults = [r for r in logs if r["msg"] == "fault raised"]
    assert not faults, faults
    assert serve.proc.returncode == 0
