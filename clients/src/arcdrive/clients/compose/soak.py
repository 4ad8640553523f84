"""The soak: daemon and twin as processes (``arcdrive serve``, ``arcdrive twin``, real time,
2.5 kHz, loopback zenoh), faults injected by the daemon's ``[axes.x.drive.faults]``, the
daemon's own recorder on, and this process as the client: it commands sinusoids, clears
faults and re-enables after each safe stop, and at the end reports what held.

    report = run(duration_s=120.0)        # dict, see ``Report``

Thresholds (FAULTS.md): the injected faults are ones the daemon must ride through (loss capped
at 2 in a row, far below the 50 ms watchdog (``safety.watchdog_s``); duplicates and reordering dropped by the SYNC
order; corruption rejected by the codec or caught by the stroke and following-error guards), so a
safe stop is a finding, listed with its fault in ``faults_seen``; each is traced in the
recording to a corrupted frame or counted unexplained (``soak_trace``). The daemon is restarted
at half time. Data lost counts outbox drops and batches missing from either recording.
"""
from __future__ import annotations

import contextlib
import csv
import json
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.api.session import ZenohOptions
from arcdrive.clients.compose import realtime_settings, soak_trace
from arcdrive.clients.compose.processes import ManagedProcess
from arcdrive.protocol.enums import DriveState, fault_names
from arcdrive.protocol.errors import ArcdriveError
from arcdrive.service.streaming.recording_files import recordings

PORT = 17790
DRIVE_TIMEOUT_S = 10.0   # for the twin to answer a new daemon, as the CLI's --drive-timeout-s
FAULTS = {"loss_p": 0.01, "max_consecutive_loss": 2, "duplicate_p": 0.002, "reorder_p": 0.002,
          "corrupt_p": 0.0005, "seed": 1}


@dataclass
class Report:
    duration_s: float
    cycles: int
    overruns: int
    overrun_fraction: float
    missed_feedback: int
    faults_injected: int         # by the daemon's fault layer, by kind in ``injected``
    injected: dict
    safe_stops: int              # faults raised (each ended at 0 V, disabled), then recovered
    faults_seen: list            # which faults those were
    safe_stops_traced: list      # each stop's onset in the recording and its cause (soak_trace)
    unexplained_safe_stops: int  # stops that are none of what the injected faults may cause
    recoveries: int
    daemon_starts: int           # the daemon is restarted once, at half time
    recordings: int              # files of the recording series (one per start)
    recorded_rows: int
    recorder_gaps: int
    outbox_dropped: int
    data_lost_samples: int       # beyond the last unflushed batch (expected 0)


def _daemon_toml(path: Path, record: Path, port: int) -> None:
    faults = "\n".join(f"{k} = {v}" for k, v in FAULTS.items())
    path.write_text(f"""
[loop]
clock = "realtime"
{realtime_settings.loop_toml()}[zenoh]
listen = ["tcp/127.0.0.1:{port}"]
[stream]
queue_size = 4096
[axes.x]
record_path = "{record}"
[axes.x.drive]
backend = "zenoh"
[axes.x.drive.faults]
{faults}
""")


def _exercise(drive: DriveClient, until: float, tally: dict) -> None:
    """Sinusoids until ``until``; after every safe stop: clear, re-enable, move back to 0."""
    while time.monotonic() < until:
        try:
            st = drive.status()
            if st.faults:
                tally["safe_stops"] += 1
                tally["faults_seen"].append(fault_names(st.faults))
                drive.clear_fault()
                time.sleep(0.1)
                continue
            if st.state is not DriveState.OPERATION_ENABLED:
                drive.enable()
                time.sleep(0.1)
                tally["recoveries"] += tally["safe_stops"] > tally["recoveries"]
                drive.move_p2p(0.0, 0.1, 1.0, wait=True, timeout_s=10)
                continue
            drive.move_sine(0.02, 4.0, 0.0, min(5.0, max(until - time.monotonic(), 0.5)),
                            wait=True, timeout_s=15)
        except ArcdriveError:
            time.sleep(0.1)              # a fault mid-move: the next pass handles it


def _lost_batches(path: Path) -> tuple[int, int]:
    """(rows, batches missing inside the file) of one recording: each start numbers from 0."""
    rows = list(csv.reader(path.read_text().splitlines()[1:]))
    seqs = sorted({int(r[0]) for r in rows})
    return len(rows), (seqs[-1] - seqs[0] + 1 - len(seqs)) if seqs else 0


def _columns(path: Path) -> dict:
    """t_s, y_m, cycle and flags of one recording, as arrays."""
    rows = list(csv.DictReader(path.read_text().splitlines()))
    return {k: np.array([float(r[k]) for r in rows]) for k in ("t_s", "y_m")} | \
        {k: np.array([int(r[k]) for r in rows]) for k in ("cycle", "flags")}


def run(duration_s: float = 120.0, workdir: Path | None = None, port: int = PORT) -> dict:
    """The soak, with the daemon restarted (SIGTERM, start again) at half time: both of its
    recordings must be complete. ``port``: the daemon's loopback port (tests pass their own)."""
    tally = {"safe_stops": 0, "recoveries": 0, "faults_seen": []}
    totals = {"cycles": 0, "overruns": 0, "missed_feedback": 0, "faults_injected": 0,
              "recorder_gaps": 0, "outbox_dropped": 0}
    injected: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(workdir or tmp)
        record = work / "soak.csv"
        _daemon_toml(work / "axis.toml", record, port)
        (work / "twin.toml").write_text(f'[node]\naxis = "x"\ntransport = "zenoh"\n{realtime_settings.node_toml()}'
                                        f'[node.zenoh]\nconnect = ["tcp/127.0.0.1:{port}"]\n')
        end = time.monotonic() + duration_s
        # the daemon first (the twin connects to it), the twin once it listens; the twin stays
        # up across the daemon's restart and reconnects to the new one
        with contextlib.ExitStack() as twin_scope:
            for half in (0, 1):
                until = end if half else time.monotonic() + duration_s / 2
                with ManagedProcess(["serve", "--config", str(work / "axis.toml")],
                                    work / f"serve-{half}.log", '"ready"'):
                    if half == 0:
                        twin_scope.enter_context(ManagedProcess(
                            ["twin", "--config", str(work / "twin.toml")], work / "twin.log", "ready"))
                    with DriveClient("x", ZenohOptions.resolve([f"tcp/127.0.0.1:{port}"])) as drive:
                        # as `move --enable` and `control enable` do: an Enable before the
                        # twin is back (it reconnects to the new daemon) faults the axis with
                        # FEEDBACK_WATCHDOG once the watchdog's time has passed
                        drive.wait_drive(DRIVE_TIMEOUT_S)
                        _exercise(drive, until, tally)
                        st = drive.status()
                        counts = {e.key[6:]: int(e.value) for e in drive.config().entries
                                  if e.key.startswith("count.")}
                totals["cycles"] += st.stats.cycles
                totals["overruns"] += st.stats.overruns
                totals["missed_feedback"] += st.stats.missed_feedback
                for k in ("faults_injected", "recorder_gaps", "outbox_dropped"):
                    totals[k] += counts.get(k, 0)
                for k, v in counts.items():
                    if k.startswith("fault_") and v:
                        injected[k[6:]] = injected.get(k[6:], 0) + v
        files = recordings(record)
        per_file = [_lost_batches(f) for f in files]
        traced = soak_trace.trace([_columns(f) for f in files], tally["faults_seen"])
    missing = sum(m for _, m in per_file)
    report = Report(
        duration_s=duration_s, cycles=totals["cycles"], overruns=totals["overruns"],
        overrun_fraction=round(totals["overruns"] / max(totals["cycles"], 1), 5),
        missed_feedback=totals["missed_feedback"], faults_injected=totals["faults_injected"],
        injected=injected, safe_stops=tally["safe_stops"], faults_seen=tally["faults_seen"],
        safe_stops_traced=traced, unexplained_safe_stops=sum(t["cause"] is None for t in traced),
        recoveries=tally["recoveries"], daemon_starts=2, recordings=len(files),
        recorded_rows=sum(r for r, _ in per_file), recorder_gaps=totals["recorder_gaps"],
        outbox_dropped=totals["outbox_dropped"],
        data_lost_samples=totals["outbox_dropped"] * 50 + missing * 50)
    return asdict(report)


def format_report(r: dict) -> str:
    return "\n".join(f"{k:22s} {json.dumps(v)}" for k, v in r.items())
