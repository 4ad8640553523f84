"""The soak: daemon and twin as processes (``arcdrive serve``, ``arcdrive twin``, real time,
2.5 kHz, loopback zenoh), faults injected by the daemon's ``[axes.x.drive.faults]``, the
daemon's own recorder on, and this process as the client: it commands sinusoids, clears
faults and re-enables after each safe stop, and at the end reports what held.

    report = run(duration_s=120.0)        # dict, see ``Report``

Thresholds (FAULTS.md): real time over zenoh on a loaded 2-core machine loses runs of 3-10
frames from scheduling alone, so the soak's watchdog is ``WATCHDOG_CYCLES`` = 100 (40 ms), and
the injected loss is capped at 2 in a row. Data lost counts recorder cycle gaps, outbox drops
and, after the run, batches missing from the recording.
"""
from __future__ import annotations

import csv
import json
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from arcdrive.clients.api.client import DriveClient
from arcdrive.clients.api.session import ZenohOptions
from arcdrive.clients.compose.processes import ManagedProcess
from arcdrive.protocol.enums import DriveState
from arcdrive.protocol.errors import ArcdriveError

PORT = 17790
WATCHDOG_CYCLES = 100
FAULTS = {"loss_p": 0.01, "max_consecutive_loss": 2, "duplicate_p": 0.002, "reorder_p": 0.002,
          "corrupt_p": 0.0005, "seed": 1}


@dataclass
class Report:
    duration_s: float
    cycles: int
    overruns: int
    missed_feedback: int
    faults_injected: int
    injected: dict
    ridden_through: int          # injected faults not followed by a safe stop
    safe_stops: int              # faults raised (each ended at 0 V, disabled), then recovered
    recoveries: int
    recorded_rows: int
    recorder_gaps: int
    outbox_dropped: int
    data_lost_samples: int       # beyond the last unflushed batch (expected 0)


def _daemon_toml(path: Path, record: Path) -> None:
    faults = "\n".join(f"{k} = {v}" for k, v in FAULTS.items())
    path.write_text(f"""
[loop]
clock = "realtime"
[zenoh]
listen = ["tcp/127.0.0.1:{PORT}"]
[stream]
queue_size = 4096
[axes.x]
record_path = "{record}"
[axes.x.safety]
watchdog_cycles = {WATCHDOG_CYCLES}
[axes.x.drive]
backend = "zenoh"
[axes.x.drive.faults]
{faults}
""")


def run(duration_s: float = 120.0, workdir: Path | None = None) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(workdir or tmp)
        record = work / "soak.csv"
        _daemon_toml(work / "axis.toml", record)
        (work / "twin.toml").write_text(
            f'[node]\naxis = "x"\ntransport = "zenoh"\nclock = "realtime"\n'
            f'[node.zenoh]\nconnect = ["tcp/127.0.0.1:{PORT}"]\n')
        with ManagedProcess(["serve", "--config", str(work / "axis.toml")], work / "serve.log",
                            '"ready"'), \
                ManagedProcess(["twin", "--config", str(work / "twin.toml")], work / "twin.log",
                               "ready"), \
                DriveClient("x", ZenohOptions.resolve([f"tcp/127.0.0.1:{PORT}"])) as drive:
            s0 = drive.status()
            safe_stops = recoveries = 0
            end = time.monotonic() + duration_s
            while time.monotonic() < end:
                try:
                    st = drive.status()
                    if st.faults:
                        safe_stops += 1
                        drive.clear_fault()
                        time.sleep(0.1)
                        continue
                    if st.state is not DriveState.OPERATION_ENABLED:
                        drive.enable()
                        time.sleep(0.1)
                        recoveries += st.t_s > s0.t_s and safe_stops > recoveries
                        drive.move_p2p(0.0, 0.1, 1.0, wait=True, timeout_s=10)
                        continue
                    drive.move_sine(0.02, 4.0, 0.0, min(5.0, max(end - time.monotonic(), 0.5)),
                                    wait=True, timeout_s=15)
                except ArcdriveError:
                    time.sleep(0.1)              # a fault mid-move: the next pass handles it
            st = drive.status()
            counts = {e.key[6:]: int(e.value) for e in drive.config().entries
                      if e.key.startswith("count.")}
        rows = list(csv.reader(record.read_text().splitlines()))[1:]
    seqs = sorted({int(r[0]) for r in rows})
    missing_batches = (seqs[-1] - seqs[0] + 1 - len(seqs)) if seqs else 0
    injected = {k[6:]: v for k, v in counts.items() if k.startswith("fault_") and v}
    total = counts.get("faults_injected", 0)
    report = Report(
        duration_s=duration_s, cycles=st.stats.cycles, overruns=st.stats.overruns,
        missed_feedback=st.stats.missed_feedback, faults_injected=total, injected=injected,
        ridden_through=max(total - safe_stops, 0), safe_stops=safe_stops, recoveries=recoveries,
        recorded_rows=len(rows), recorder_gaps=counts.get("recorder_gaps", 0),
        outbox_dropped=counts.get("outbox_dropped", 0),
        data_lost_samples=counts.get("outbox_dropped", 0) * 50 + missing_batches * 50)
    return asdict(report)


def format_report(r: dict) -> str:
    return "\n".join(f"{k:18s} {json.dumps(v)}" for k, v in r.items())
