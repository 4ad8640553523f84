"""The README's "Using it as a service" block, run exactly as written: the shipped configs,
real time, every command a process. Lines ending in ``&`` run in the background (the twin and
the daemon are waited for until they say they are ready, as a person would); ``wait %k`` waits
for the k-th background job. Every foreground step must exit 0, and the daemon must raise no
fault from start to stop."""
from __future__ import annotations

import json
import re
import shlex
import shutil
import signal
import time
from pathlib import Path

import pytest

from arcdrive.clients.recording import summary_path
from arcdrive.service.streaming.recording_files import read_recording, recordings
from cli_rig import CliProcess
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
    assert lines[0].startswith("arcdrive serve --config deploy/axis-x.toml")
    assert any(ln.startswith("arcdrive analyze run.csv") for ln in lines)
    assert all(ln.startswith(("arcdrive ", "wait ")) for ln in lines)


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


def _deploy_on(tmp_path: Path, port: int) -> dict[str, str]:
    """The shipped deploy/ with the one endpoint of the README's configs (zenoh's default
    7447) moved to ``port``, and the clients pointed there through $ARCDRIVE_CONNECT: the block
    runs as written, and two runs of the suite on one machine never share a port."""
    shutil.copytree(ROOT / "deploy", tmp_path / "deploy")
    for name in ("axis-x.toml", "twin-x.toml"):
        f = tmp_path / "deploy" / name
        text = f.read_text()
        assert "tcp/127.0.0.1:7447" in text
        f.write_text(text.replace("tcp/127.0.0.1:7447", f"tcp/127.0.0.1:{port}"))
    return {"ARCDRIVE_CONNECT": f"tcp/127.0.0.1:{port}"}


@pytest.mark.slow
def test_the_readme_service_sequence_runs_as_written_in_real_time(tmp_path, port):
    """A step that fails while the host stopped the virtual CPUs for 5 ms or more is an
    expected failure naming those stalls (tests/host_watch.py); any other failure fails."""
    with HostWatch() as host:
        step = [0.0, float("inf")]                     # the running step's monotonic window
        try:
            _run_the_block(tmp_path, port, step)
        except AssertionError as err:
            blame_host(host, err, *step)
            raise


def _the_record_is_whole(out: Path) -> None:
    """The client's recording holds the loop's telemetry of its whole run, with no gap: a
    record short of it (2026-12-17: `analyze` later found under 100 moving samples in a 20 s
    run.csv) fails here, with the recorder's own summary, and not later as a bad analysis."""
    summary = json.loads(summary_path(out).read_text())
    brief = {k: summary[k] for k in ("samples", "batches", "loop_duration_s", "wall_s",
                                     "ended_by", "gaps", "discontinuities")}
    assert summary["ended_by"] == "duration" and not summary["gaps"] \
        and not summary["discontinuities"], f"run.csv is not whole: {brief}"
    assert summary["loop_duration_s"] >= 0.9 * summary["wall_s"], f"run.csv is short: {brief}"


def _run_the_block(tmp_path, port, step):
    env = _deploy_on(tmp_path, port)
    jobs: list[CliProcess] = []
    started: dict[int, float] = {}                   # a background job's start, by index
    outputs = []
    try:
        for line in readme_block():
            step[:] = [time.monotonic(), float("inf")]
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
        assert (tmp_path / "run.csv").stat().st_size > 0 and (tmp_path / "run.rrd").exists()
        assert any((tmp_path / "out" / "analysis").iterdir())
        [own] = recordings(tmp_path / "recordings" / "x.arrow")
        assert len(read_recording(own)["cycle"]) > 2500 * 10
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
