"""``arcdrive record``: every sequence gap reported with its range; the file survives kill -9."""
from __future__ import annotations

import json

import numpy as np
import pytest

from arcdrive.clients.recording import SeqTracker, read_csv
from arcdrive.clients.recording.gaps import Discontinuity, Gap
from cli_rig import CliProcess
from fake_daemon import PERIOD_S, theta_at


def test_record_reports_every_gap_and_writes_exactly_what_arrived(daemon, endpoint, tmp_path):
    out = tmp_path / "run.csv"
    drop = frozenset({3, 4, 11})
    with CliProcess("record", "--out", str(out), "--samples", "800", "--connect", endpoint) as cli:
        daemon.wait_for_telemetry_subscriber(estimates=True)
        daemon.publish_batches(20, drop=drop)  # 17 arrive; 800 samples = the first 16 of them
        assert cli.wait(30) == 0, cli.lines
    err = "\n".join(cli.lines["stderr"])
    assert "gap: telemetry seq 3..4 missing (2 messages), 100 samples (cycles 150..249" in err
    assert "gap: telemetry seq 11 missing (1 message), 50 samples (cycles 550..599" in err
    text = "\n".join(cli.lines["stdout"])
    assert "recorded 800 samples in 16 batches" in text
    assert "gaps: 2 (3 batches, 150 samples missing): seq 3..4 missing (2 messages); seq 11" in text

    data = read_csv(out)
    received = [s for s in range(20) if s not in drop][:16]
    assert np.array_equal(np.unique(data["seq"]), received)
    expected_cycles = np.concatenate([np.arange(50 * s, 50 * s + 50) for s in received])
    assert np.array_equal(data["cycle"], expected_cycles)
    assert np.allclose(data["t_s"], expected_cycles * PERIOD_S, rtol=0, atol=1e-12)
    assert np.allclose(data["e_m"], data["y_m"] - data["y_d_m"], atol=1e-15)

    summary = json.loads((tmp_path / "run.summary.json").read_text())
    assert summary["gaps"] == [{"first_seq": 3, "last_seq": 4, "batches": 2, "samples": 100},
                               {"first_seq": 11, "last_seq": 11, "batches": 1, "samples": 50}]
    assert summary["samples"] == 800 and summary["batches"] == 16
    assert summary["theta_units"]["M"] == "V*s^2/m"

    # one Estimates after every odd batch; all up to the last sample (batch 18) are kept, and
    # the one after batch 19 may have overtaken the telemetry (zenoh orders keys separately)
    est = read_csv(tmp_path / "run.estimates.csv")
    assert list(est["seq"][:9]) == list(range(9)) and len(est["seq"]) <= 10
    assert est["t_s"][8] == pytest.approx(899 * PERIOD_S) and data["t_s"][-1] == pytest.approx(949 * PERIOD_S)
    for row, k in enumerate(est["seq"]):
        for i, entry in enumerate(theta_at(int(k))):
            assert est[entry.name][row] == entry.value
            assert est[f"{entry.name}_min"][row] == entry.min
            assert est[f"{entry.name}_max"][row] == entry.max


def test_record_file_is_complete_up_to_the_last_batch_after_kill_9(daemon, endpoint, tmp_path):
    out = tmp_path / "killed.csv"
    with CliProcess("record", "--out", str(out), "--progress", "--connect", endpoint) as cli:
        daemon.wait_for_telemetry_subscriber(estimates=True)
        daemon.publish_batches(7)
        cli.wait_line("batch seq 6 on disk, 350 samples")
        assert cli.kill9() < 0  # killed, no chance to clean up
    lines = out.read_text().split("\n")
    assert lines[-1] == ""  # ends on a newline: no half-written line
    assert len(lines) == 1 + 350 + 1
    data = read_csv(out)
    assert np.array_equal(data["cycle"], np.arange(350))
    assert not (tmp_path / "killed.summary.json").exists()


def test_record_idle_timeout_is_an_error(daemon, endpoint, tmp_path):
    with CliProcess("record", "--out", str(tmp_path / "idle.csv"), "--idle-timeout-s", "0.5",
                    "--connect", endpoint) as cli:
        assert cli.wait(30) == 4
    assert any("no telemetry for 0.5 s" in line for line in cli.lines["stderr"])


@pytest.mark.parametrize("seqs, expected", [
    ([0, 1, 2], []),
    ([5, 9], [Gap(6, 8, 3)]),
    ([2**32 - 2, 2**32 - 1, 0, 3], [Gap(1, 2, 2)]),  # wraps without a false gap
    ([2**32 - 1, 1], [Gap(0, 0, 1)]),  # a gap across the wrap
    ([7, 8, 0], [Discontinuity(9, 0)]),  # a publisher restart is not a gap
])
def test_seq_tracker(seqs, expected):
    tracker = SeqTracker()
    found = [r for r in map(tracker.feed, seqs) if r is not None]
    assert found == expected


def test_record_sigterm_ends_with_the_summary(daemon, endpoint, tmp_path):
    out = tmp_path / "term.csv"
    with CliProcess("record", "--out", str(out), "--progress", "--connect", endpoint) as cli:
        daemon.wait_for_telemetry_subscriber(estimates=True)
        daemon.publish_batches(3)
        cli.wait_line("batch seq 2 on disk, 150 samples")
        cli.proc.terminate()  # SIGTERM, by pid
        assert cli.wait(30) == 0, cli.lines
    assert "recorded 150 samples in 3 batches" in "\n".join(cli.lines["stdout"])
    summary = json.loads((tmp_path / "term.summary.json").read_text())
    assert summary["ended_by"] == "interrupt" and summary["gaps"] == []


def test_record_duration_stops_by_wall_time(daemon, endpoint, tmp_path):
    daemon.start_loop()
    with CliProcess("record", "--out", str(tmp_path / "d.csv"), "--duration-s", "0.5",
                    "--connect", endpoint) as cli:
        assert cli.wait(30) == 0, cli.lines
    text = "\n".join(cli.lines["stdout"])
    assert "ended by duration" in text and "gaps: 0" in text
    assert len(read_csv(tmp_path / "d.csv")["t_s"]) > 0
