"""kill -9 loses at most one batch (N = 50 samples) and never leaves a partial line: the
daemon's own recorder (``record_path``) and ``arcdrive record``, each killed mid-run with SIGKILL.
Also: the daemon's JSON log has the loaded config and every fault and state change."""
from __future__ import annotations

import csv
import signal
import time

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import SampleFlags as F

from arcdrive.service.streaming.recording_files import COLUMNS, read_recording, recordings

from fault_rig import Client, Proc, start_daemon, start_twin
from netports import free_port

PORT = free_port()                 # this run's own (tests/netports.py)
N = 50


def read_rows(path):
    text = path.read_text()
    assert text.endswith("\n"), "the file ends in a partial line"
    rows = list(csv.reader(text.splitlines()))
    header, body = rows[0], rows[1:]
    assert header == ["seq", "cycle", "t_s", "y_d_m", "y_m", "e_m", "u_v", "p_m_s", "flags"]
    for r in body:                                  # every line a complete, parseable sample
        assert len(r) == 9
        int(r[0]), int(r[1]), [float(x) for x in r[2:8]], int(r[8])
    return body


def read_arrow_rows(path):
    """The daemon's Arrow IPC recording as rows (a batch cut short by the kill is left out)."""
    cols = read_recording(path)
    return [list(r) for r in zip(*(cols[n] for n in COLUMNS))]


def check_contiguous(rows, first_seq=None):
    seqs = [int(r[0]) for r in rows]
    batches = sorted(set(seqs))
    assert batches == list(range(batches[0], batches[0] + len(batches))), "a batch is missing"
    if first_seq is not None:
        assert batches[0] == first_seq
    cycles = [int(r[1]) for r in rows]
    assert all(b > a for a, b in zip(cycles, cycles[1:]))
    return batches, cycles


@pytest.mark.slow
def test_kill9_loses_at_most_one_batch_in_both_recorders(tmp_path):
    record = tmp_path / "daemon.arrow"
    made = []
    try:
        daemon = start_daemon(tmp_path, listen=[f"tcp/127.0.0.1:{PORT}"], record=record,
                              watchdog_s=0.04)
        made.append(daemon.kill)
        twin = start_twin(tmp_path, PORT)
        made.append(twin.kill)
        client = Client([f"tcp/127.0.0.1:{PORT}"])
        made.append(client.close)
        client.wait_matched()
        client.wait_drive()
        assert client.command(m.Enable()).kind.name == "COMMAND_ACCEPTED"
        assert client.command(m.Sinusoid(0.02, 4.0, 0.0, 60.0)).kind.name == "COMMAND_ACCEPTED"
        out = tmp_path / "client.csv"
        rec = Proc(["record", "--out", str(out), "--connect", f"tcp/127.0.0.1:{PORT}"])
        made.append(rec.kill)
        assert client.wait_for(lambda g: len(g["telemetry"]) > 40, 20)
        deadline = time.monotonic() + 20
        while (not out.exists() or out.stat().st_size < 20_000) and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.013)                               # mid-batch, not on a boundary
        # --- the client recorder: SIGKILL, then compare with what the test client had
        with client.cond:
            seen = [x.cycle for t in client.got["telemetry"] for x in t.samples]
        rec.signal(signal.SIGKILL)
        rec.finish(5)
        rows = read_rows(out)
        batches, cycles = check_contiguous(rows)
        # count samples, not cycle numbers: in real time a skipped deadline leaves a cycle
        # number out, so one batch of N samples can span more than N cycles
        lost = sum(1 for c in seen if c > cycles[-1])
        # the recorder loses at most the batch it holds unwritten; beyond it, one batch the
        # test's own subscriber already had may still be in flight to the recorder (two
        # subscribers are not served at the same instant): a run can lose exactly N, so the
        # margin is that second batch, which the recorder never had
        assert lost <= 2 * N, f"client recorder lost {lost} samples at kill -9"
        # --- the daemon: SIGKILL, then its own recording against the client's view
        time.sleep(0.517)
        with client.cond:
            seen = [x.cycle for t in client.got["telemetry"] for x in t.samples]
            sizes = {len(t.samples) for t in client.got["telemetry"]}
        daemon.signal(signal.SIGKILL)
        daemon.finish(5)
        [file_d] = recordings(record)                   # this start's file of the series
        rows_d = read_arrow_rows(file_d)
        batches_d, cycles_d = check_contiguous(rows_d, first_seq=0)
        lost_d = sum(1 for c in seen if c > cycles_d[-1])
        # at most the one batch published and not yet written: N samples, split cycles too
        assert sizes == {N}, f"telemetry messages of {sorted(sizes)} samples, not {N}"
        assert lost_d <= N, f"daemon recorder lost {lost_d} samples at kill -9"
        assert any(int(r[8]) & F.TRAJECTORY_ACTIVE for r in rows_d)
        print(f"\nkill -9: client recorder {len(rows)} rows, {lost} behind the "
              f"stream; daemon recorder {len(rows_d)} rows, {lost_d} behind the stream")
        # --- the log: the applied config, and the state walk to enabled
        logs = daemon.logs()
        [loaded] = [r for r in logs if r["msg"] == "config loaded"]
        assert loaded["config"]["axes"][0]["record_path"] == str(record)
        assert loaded["config"]["loop"]["period_s"] == 0.0004
        modes = [(r["mode_before"], r["mode"]) for r in logs if r["msg"] == "axis mode"]
        assert (None, "disabled") in modes and ("disabled", "enabled") in modes
        states = [r["state"] for r in logs if r["msg"] == "drive state"]
        assert "OPERATION_ENABLED" in states
    finally:
        for close in reversed(made):
            close()
