"""A twin made from a recording of arcdrive's own service, checked by replaying it.

1. **Record**: the daemon's control loop (``ControlLoop`` with ``AxisCore``, the axis of a
   daemon config) runs the paper's sinusoid on a twin with undeclared effects, through the
   in-process drive under a fake clock, in **lockstep** (u_k from y_k, one T_s per command:
   repeatable to the bit; real time adds one cycle of computation delay and the machine's
   timing, see README). The telemetry is written as ``arcdrive record`` writes it.
2. **Build** a twin from that recording alone: ``analyze`` + ``twin_toml`` (the analyzer
   never sees the twin's config).
3. **Replay** the recording's reference on the new twin under the same daemon config's law and
   gains (``replay.DaemonLaw``), beside the rigid base fit: tracking-error correlation and
   L2[e] against the recorded run.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path

from arcdrive.clients.compose.replay import ReplayResult, controller_factory, replay
from arcdrive.clients.ident import analyze, load, parse_columns
from arcdrive.clients.ident.twinout import write_twin
from arcdrive.clients.recording.writer import RecordWriter
from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import fault_names
from arcdrive.protocol.errors import DriveFault
from arcdrive.service.config import load_config
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.clock import FakeClock
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.streaming.outbox import Outbox
from arcdrive.twin import Stage, StageParams
from arcdrive.twin.config import effects_from_list, load_twin_config

COLUMNS = "time=t_s,position=y_m,input=u_v,reference=y_d_m"   # of an `arcdrive record` file
DAEMON = """# the daemon of the twin check: lockstep, the in-process drive
[loop]
clock = "lockstep"
[axes.x]
law = "DCARC1"
[axes.x.drive]
backend = "inprocess"
"""
# the demo's undeclared effects (README): a 23.7 mm ripple and a 37 Hz force
EFFECTS = [{"kind": "position_periodic", "period_m": 0.0237, "amplitude_v": 0.01},
           {"kind": "time_periodic", "frequency_hz": 37.0, "amplitude_v": 0.01}]
SINE = {"amplitude_m": 0.05, "omega_rad_s": 4.0, "duration_s": 10.0}   # the paper's, Sec. 5.3
HOLD_S = 0.5   # recorded after the sinusoid ends


@dataclass(frozen=True)
class TwinCheck:
    recording: Path
    twin: Path
    base: Path
    daemon_config: Path
    result: ReplayResult


def record_service_run(out: Path, effects: list[dict] = EFFECTS, params: StageParams | None = None,
                       daemon_config: Path | None = None) -> tuple[Path, Path]:
    """The paper's sinusoid through the daemon's loop (lockstep, in-process drive, fake clock)
    on a twin with ``effects``; returns (recording, daemon config)."""
    out.mkdir(parents=True, exist_ok=True)
    if daemon_config is None:
        daemon_config = out / "daemon.toml"
        daemon_config.write_text(DAEMON)
    cfg = load_config(daemon_config)
    period = cfg.loop.period_s
    core = AxisCore(cfg.axes[0], period)
    stage = Stage(params or StageParams(), effects_from_list(effects))
    slot = AxisSlot(core, InProcessDrive(stage))
    box = Outbox(1_000_000)
    loop = ControlLoop([slot], cfg.loop, FakeClock(0.0), box, cfg.stream)
    slot.inbox.put((m.Enable(), 1))
    slot.inbox.put((m.Sinusoid(SINE["amplitude_m"], SINE["omega_rad_s"], 0.0, SINE["duration_s"]), 2))
    loop.run(threading.Event(), max_cycles=int((SINE["duration_s"] + HOLD_S) / period))
    path = out / "run.csv"
    writer = RecordWriter(path)
    seq = 0
    while (item := box.take(0.0)) is not None:
        if item.kind == "telemetry":
            writer.write_telemetry(seq, item.message)
            seq += 1
    writer.close()
    if core.faults:
        raise DriveFault(f"the recorded run faulted ({fault_names(core.faults)}); its recording, "
                         f"{path}, holds what led to it")
    return path, daemon_config


def check(out: Path, effects: list[dict] = EFFECTS) -> TwinCheck:
    recording, daemon = record_service_run(out, effects)
    columns = parse_columns(COLUMNS)
    rec = load(recording, columns)
    twin, base = write_twin(analyze(rec), str(recording), out / "twin.toml", columns["input"].scale)
    result = replay(*load_twin_config(twin), rec, controller_factory(f"daemon:{daemon}", 1.0 / rec.sample_rate_hz),
                    load_twin_config(base))
    return TwinCheck(recording, twin, base, daemon, result)
