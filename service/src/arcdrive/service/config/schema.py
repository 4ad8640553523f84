"""The daemon's configuration: frozen dataclasses, SI units in the names.

Each key is declared once, as a field with ``setting`` (default, meaning, range; the unit is
its name's suffix): the loader, the reference (``python -m arcdrive.service.config``) and the
tests of the docstring of ``arcdrive.service.config`` and of ``deploy/*.toml`` derive from it.
[drive.faults] is declared by the drive's ``FaultPlan`` and a law's gains by its config
dataclass (``LAWS``); ``TABLES`` names them all. Undeclared plant effects never appear here:
they belong to the twin.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from arcdrive.protocol.limits import TELEMETRY_N_MAX
from arcdrive.service.config.settings import setting
from arcdrive.service.drive.faults import FaultPlan
from arcdrive.service.law.controller import LAWS


DEFAULT_LAW = "DCARC1"


class ClockMode(str, Enum):
    REALTIME = "realtime"    # absolute deadlines on the monotonic clock; synchronous drive cycles
    LOCKSTEP = "lockstep"    # each cycle waits for the drive's answer; deterministic, unpaced


@dataclass(frozen=True, slots=True)
class LoopConfig:
    """[loop]"""
    period_s: float = setting(0.4e-3, "T_s, Sec. 5.3", lo=1e-4, hi=0.1)
    clock: ClockMode = setting(ClockMode.REALTIME, "realtime: synchronous drive cycles on the "
                               "monotonic clock; lockstep: each cycle waits for the drive's answer")
    lockstep_timeout_s: float = setting(0.05, "lockstep: a cycle without an answer within this "
                                        "counts as missed", lo=0.0, hi=10.0, lo_open=True)
    cpu: int | None = setting(None, "pin the loop thread to this CPU (os.sched_setaffinity)",
                              lo=0, hi=1023)
    fifo_priority: int | None = setting(None, "SCHED_FIFO priority of the loop thread when "
                                        "permitted, else a log line", lo=1, hi=99)
    process_fifo_priority: int | None = setting(None, "SCHED_FIFO for the daemon's other threads, "
                                                "zenoh's included (set before the session opens); "
                                                "below fifo_priority", lo=1, hi=99)
    spin_s: float = setting(0.0, "busy-wait this long before each deadline (0: pure sleep; costs a "
                            "core)", lo=0.0, hi=0.01)
    cpu_latency_us: int | None = setting(None, "hold the CPUs' wake-up latency at this while the "
                                         "daemon runs (/dev/cpu_dma_latency; 0: idle CPUs poll)",
                                         lo=0, hi=1_000_000)
    gil_switch_s: float = setting(1e-4, "sys.setswitchinterval: how long another thread may hold "
                                  "the GIL before the loop thread gets it", lo=1e-6, hi=0.1)
    split: bool = setting(True, "real time, DCARC, a zenoh, CAN FD or in-process drive: stream a 100 ms "
                          "horizon and let the drive close u_s on its own position (the split "
                          "exchange, service/README.md); false: u every cycle")
    split_every: int = setting(8, "split: one exchange with the drive every this many periods "
                               "(3.2 ms at 2.5 kHz); the drive runs the SYNCs between on its own "
                               "position from the horizon it holds, and answers them all in the "
                               "next answer; 1: every period", lo=1, hi=10)


@dataclass(frozen=True, slots=True)
class ZenohConfig:
    """[zenoh]. None = not given: over ``config_file`` the file's value stays, else the default
    applies."""
    mode: str | None = setting(None, "peer (default) or client (behind a router)")
    listen: tuple[str, ...] | None = setting(None, "endpoints to listen on (default: none)")
    connect: tuple[str, ...] | None = setting(None, "endpoints to connect to (default: none)")
    multicast_scouting: bool | None = setting(None, "default off: never talk to the host's network")
    config_file: str | None = setting(None, "a zenoh JSON5 config (auth, TLS, ACL); the keys "
                                      "above override it")
    connect_timeout_s: float = setting(5.0, "no endpoint answers within this: the start fails",
                                       lo=0.0, hi=3600.0, lo_open=True)
    allow_insecure: bool = setting(False, "accept endpoints beyond loopback without usrpwd or "
                                   "mutual TLS")


@dataclass(frozen=True, slots=True)
class StreamConfig:
    """[stream]"""
    telemetry_batch: int = setting(50, "samples per Telemetry message (the protocol's N)",
                                   lo=1, hi=TELEMETRY_N_MAX)
    estimates_rate_hz: float = setting(100.0, "Estimates messages per second", lo=100.0, hi=10000.0)
    status_rate_hz: float = setting(10.0, "Status messages per second", lo=0.1, hi=1000.0)
    queue_size: int = setting(1024, "publisher queue (items); full: dropped and counted",
                              lo=8, hi=1_000_000)


@dataclass(frozen=True, slots=True)
class DriveConfig:
    """[axes.<name>.drive]: the backend, and the keys its own parser reads (drive/)."""
    backend: str = setting("inprocess", "inprocess (a plant in this process, composer only), "
                           "zenoh or can")
    interface: str = setting("virtual", "can: a python-can interface (socketcan, virtual, "
                             "udp_multicast, ...)")
    channel: str = setting("arcdrive", "can: the bus channel (can0, a virtual bus name, a "
                           "multicast group)")
    port: int | None = setting(None, "can/udp_multicast: the UDP port", lo=1, hi=65535)
    node_id: int = setting(1, "can: the CiA 402 node id", lo=1, hi=127)
    fd: bool = setting(True, "can: carry the split exchange in CAN FD frames (false: a classic "
                       "CAN bus, u every SYNC)")
    faults: FaultPlan | None = None       # [drive.faults]: injected link faults (tests, soak)


@dataclass(frozen=True, slots=True)
class LawTable:
    """[axes.<name>.law], instead of ``law = "..."``: besides these, the gains of the law named
    (the fields of its config, declared there: ``GAINS``)."""
    name: str = setting(DEFAULT_LAW, "DCARC1, DCARC2 or PID")
    extensions_file: str | None = setting(None, "where the law extensions `arcdrive augment` "
                                          "sent are kept across restarts (default: "
                                          "<axis>.extensions.toml beside the config file)")


@dataclass(frozen=True, slots=True)
class SafetyConfig:
    """[axes.<name>.safety]"""
    stroke_min_m: float = setting(-0.19, "soft stroke, checked on y and on every trajectory",
                                  lo=-10.0, hi=10.0)
    stroke_max_m: float = setting(0.19, "soft stroke (above stroke_min_m)", lo=-10.0, hi=10.0)
    u_limit_v: float = setting(10.0, "|u| saturation", lo=0.0, hi=100.0, lo_open=True)
    watchdog_s: float = setting(0.05, "no fresh feedback for this long: FEEDBACK_WATCHDOG, safe stop",
                                lo=1e-3, hi=10.0)
    tracking_error_max_m: float = setting(1e-3, "following-error window: |e| beyond it while the "
                                          "loop is closed: TRACKING_ERROR", lo=0.0, hi=1.0, lo_open=True)
    v_max_m_s: float = setting(2.0, "moves faster than this are INFEASIBLE", lo=0.0, hi=100.0,
                               lo_open=True)
    a_max_m_s2: float = setting(50.0, "moves accelerating harder than this are INFEASIBLE",
                                lo=0.0, hi=1e4, lo_open=True)
    omega_max_rad_s: float = setting(200.0, "sinusoids faster than this are INFEASIBLE",
                                     lo=0.0, hi=7854.0, lo_open=True)
    stop_decel_m_s2: float = setting(5.0, "deceleration of Stop (harder, up to a_max, near the "
                                     "stroke)", lo=0.0, hi=1e4, lo_open=True)


@dataclass(frozen=True, slots=True)
class MotionConfig:
    """[axes.<name>.motion]"""
    sine_ramp_s: float = setting(1.0, "amplitude ramp of a Sinusoid (law/PAPER.md item 8)",
                                 lo=0.0, hi=100.0)
    start_tolerance_m: float = setting(1e-3, "a sinusoid must start within this of y_d",
                                       lo=0.0, hi=1.0)


@dataclass(frozen=True, slots=True)
class AxisConfig:
    name: str
    law: str = setting(DEFAULT_LAW, "DCARC1, DCARC2 or PID; or an [axes.<name>.law] table")
    law_gains: Mapping[str, Any] = field(default_factory=dict)  # [axes.<n>.law]: that law's gains
    extensions_file: str | None = None    # law extensions persist here (None: nowhere)
    record_path: str | None = setting(None, "a recording series, a new file per start: "
                                      "<stem>-<UTC start>-<segment>.arrow (Arrow IPC) or .csv")
    record_rotate_mb: float = setting(256.0, "a new segment file once the current one is this big",
                                      lo=1.0, hi=1e6)
    record_keep: int = setting(20, "files of the series kept; the oldest are deleted", lo=1, hi=100000)
    record_required: bool = setting(False, "refuse to start if the recording cannot be written (else: run with it degraded, lost rows counted)")
    drive: DriveConfig = field(default_factory=DriveConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)

@dataclass(frozen=True, slots=True)
class IntakeConfig:
    """[intake]"""
    sessions_max: int = setting(65_536, "client sessions the replay guard remembers per daemon "
                                "run (each CLI call is one, about 100 B each); full: the least "
                                "recently used idle one is forgotten", lo=64, hi=10_000_000)
    session_idle_min_s: float = setting(10.0, "a session used more recently than this is never "
                                        "forgotten (a new one is refused NO_SESSION instead)",
                                        lo=0.0, hi=86_400.0)


@dataclass(frozen=True, slots=True)
class DaemonConfig:
    axes: tuple[AxisConfig, ...]
    loop: LoopConfig = field(default_factory=LoopConfig)
    zenoh: ZenohConfig = field(default_factory=ZenohConfig)
    stream: StreamConfig = field(default_factory=StreamConfig)
    intake: IntakeConfig = field(default_factory=IntakeConfig)

    def axis(self, name: str) -> AxisConfig:
        return next(a for a in self.axes if a.name == name)


def _gains() -> dict[str, type]:
    """The gain tables of ``[axes.<name>.law]``, declared by each law's config dataclass:
    one per config (with the laws it serves), then each nested table."""
    laws: dict[type, list[str]] = {}
    nested: dict[str, type] = {}
    for law, entry in LAWS.items():
        laws.setdefault(entry.config, []).append(law.name)
        nested |= {f"axes.<name>.law.{name}": cls for name, cls in entry.nested.items()}
    return {f"axes.<name>.law: {', '.join(names)}": cls for cls, names in laws.items()} | nested


# The config tables whose keys are declared with ``setting``, by their TOML path; a law's gains
# sit in [axes.<name>.law] beside LawTable's keys (after the colon: the laws it serves).
GAINS: dict[str, type] = _gains()
TABLES: dict[str, type] = {"loop": LoopConfig, "zenoh": ZenohConfig, "stream": StreamConfig,
                           "intake": IntakeConfig,
                           "axes.<name>": AxisConfig, "axes.<name>.law": LawTable,
                           **GAINS, "axes.<name>.drive": DriveConfig,
                           "axes.<name>.drive.faults": FaultPlan,
                           "axes.<name>.safety": SafetyConfig, "axes.<name>.motion": MotionConfig}
