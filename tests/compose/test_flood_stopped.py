"""The flood benchmark's ``daemon_stopped`` phase, run short: router, daemon and twin as
processes in real time, the daemon held with SIGSTOP while each EmergencyStop is put. Every
stop reaches the drive with the daemon stopped (its record is matched by session), and the
daemon shows it once it runs again; the drive's figures are timed from the put."""
from __future__ import annotations

from arcdrive.clients.compose import flood_stopped
from arcdrive.clients.compose.bench_flood import new_session


def test_every_stop_put_while_the_daemon_is_stopped_is_applied_by_the_drive(tmp_path):
    row = flood_stopped.stopped_phase(tmp_path, 3, new_session)
    assert row["phase"] == "daemon_stopped" and row["why_not"] == [], row
    assert (row["applied"], row["trials"]) == (3, 3), row
    assert (row["drive_applied"], row["drive_put"]) == (3, 3), row
    p50, p99, worst = row["drive_ms"]
    assert 0.0 < p50 <= p99 <= worst < 1000.0, row       # a loose bound: a shared host
    assert row["probes"][0] >= 200 and row["probes"][1] > 0, row
