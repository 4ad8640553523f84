"""A daemon restart mid-move, as processes: no recording row carries a position that was not
measured. The new run's first rows (the daemon's own file, and ``arcdrive record``'s across
the restart) either hold the stage's measured position or say they hold none (NO_POSITION,
with FEEDBACK_STALE); the summary counts the loop time of each run, and ``analyze`` names the
runs instead of refusing with "time must increase"."""
from __future__ import annotations

import json

import numpy as np

from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.streaming.recording_files import read_recording, recordings
from cli_rig import CliProcess, run_cli
from test_move_outcomes import SLOW_P2P, _twin, _wait_trajectory_running

COASTED_M = 1e-3   # the stage, left at 0 V at 10 mm/s, stops well within this


def _daemon_toml(tmp_path, endpoint: str) -> str:
    path = tmp_path / "axis.toml"
    path.write_text(f'[loop]\nclock = "lockstep"\nlockstep_timeout_s = 0.05\n'
                    f'[zenoh]\nlisten = ["{endpoint}"]\n'
                    f'[axes.x]\nrecord_path = "{tmp_path / "daemon.csv"}"\n'
                    '[axes.x.drive]\nbackend = "zenoh"\n')
    return str(path)


def _columns(path) -> dict[str, np.ndarray]:
    return {k: np.asarray(v, dtype=float) for k, v in read_recording(path).items()}


def _check_first_rows(y: np.ndarray, flags: np.ndarray, y_stage: float) -> int:
    """Rows before the first measured one say so; measured ones are where the stage is."""
    none = (flags.astype(int) & int(F.NO_POSITION)) != 0
    stale = (flags.astype(int) & int(F.FEEDBACK_STALE)) != 0
    assert np.all(stale[none]), "a NO_POSITION row must be FEEDBACK_STALE too"
    first = int(np.argmax(~none))
    assert not none[first:].any(), "NO_POSITION after a measured row"
    assert np.all(np.abs(y[first:first + 200] - y_stage) < COASTED_M), (y[first:first + 5], y_stage)
    return first


def test_a_restart_mid_move_records_no_invented_position(tmp_path, endpoint):
    config = _daemon_toml(tmp_path, endpoint)
    out = tmp_path / "run.csv"
    with _twin_after(tmp_path, endpoint, config) as (serve, twin):
        with CliProcess("record", "--out", str(out), "--idle-timeout-s", "120", "--connect",
                        endpoint) as record:
            with CliProcess(*SLOW_P2P, "--connect", endpoint) as move:
                _wait_trajectory_running(endpoint, beyond_m=3e-3)
                serve.proc.terminate()
                assert serve.wait(20) == 0
                assert move.wait(30) == 1, move.lines
            first_run = _columns(recordings(tmp_path / "daemon.csv")[-1])
            measured = (first_run["flags"].astype(int) & int(F.FEEDBACK_STALE)) == 0
            y_stop = float(first_run["y_m"][measured][-1])
            assert abs(y_stop) > 2e-3, "the move had not gone far enough to tell 0 from y"
            with CliProcess("serve", "--config", config) as again:
                again.wait_line('"msg": "ready"', 30, stream="stderr")
                record.wait_line("restart: the loop time went back", 60, stream="stderr")
                status = run_cli("status", "--json", "--connect", endpoint)
                assert json.loads(status.stdout)["status"]["state"] == "SWITCH_ON_DISABLED"
                record.proc.terminate()
                assert record.wait(20) == 0, record.lines
                again.proc.terminate()
                assert again.wait(20) == 0
        files = recordings(tmp_path / "daemon.csv")
        assert len(files) == 2
        new = _columns(files[-1])
        _check_first_rows(new["y_m"], new["flags"], y_stop)

    said = "\n".join(record.lines["stdout"])
    assert "loop time -" not in said and "in 2 daemon runs" in said, said
    assert "NO_POSITION" in said and "rows without a fresh position" in said, said
    rec = _columns(out)
    back = int(np.argmax(np.diff(rec["t_s"]) <= 0)) + 1       # the new run's first row
    _check_first_rows(rec["y_m"][back:], rec["flags"][back:], y_stop)
    summary = json.loads((tmp_path / "run.summary.json").read_text())
    assert [r["row"] for r in summary["restarts"]] == [back + 1]    # 1-based data rows

    analyzed = run_cli("analyze", str(out), "--columns", "time=t_s,position=y_m,input=u_v")
    assert analyzed.returncode == 2
    assert "holds 2 runs" in analyzed.stderr and "--segment K" in analyzed.stderr
    assert f"rows {back + 1}.." in analyzed.stderr, analyzed.stderr
    assert "time must increase" not in analyzed.stderr


class _twin_after:
    """The daemon first (it must be up for the twin to connect), then the twin; on the way
    out the twin last (a daemon's safe stop needs it)."""

    def __init__(self, tmp_path, endpoint: str, config: str) -> None:
        self.serve = CliProcess("serve", "--config", config)
        self.twin = _twin(tmp_path, endpoint)

    def __enter__(self):
        self.serve.__enter__()
        self.serve.wait_line('"msg": "ready"', 30, stream="stderr")
        return self.serve, self.twin.__enter__()

    def __exit__(self, *exc):
        try:
            self.serve.__exit__(*exc)
        finally:
            self.twin.__exit__(*exc)
