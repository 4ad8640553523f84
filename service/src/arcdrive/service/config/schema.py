"""The daemon's configuration: frozen dataclasses, SI units in the names.

The file format and every key are documented in ``arcdrive.service.config`` (and the sample
``deploy/axis-x.toml``). Undeclared plant effects never appear here: they belong to the twin.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from arcdrive.service.drive.faults import FaultPlan


class ClockMode(str, Enum):
    REALTIME = "realtime"    # absolute deadlines on the monotonic clock; synchronous drive cycles
    LOCKSTEP = "lockstep"    # each cycle waits for the drive's answer; deterministic, unpaced


@dataclass(frozen=True, slots=True)
class LoopConfig:
    period_s: float = 0.4e-3              # T_s, Sec. 5.3
    clock: ClockMode = ClockMode.REALTIME
    lockstep_timeout_s: float = 0.05      # a lockstep cycle without an answer counts as missed
    cpu: int | None = None                # pin the loop thread to this CPU (os.sched_setaffinity)
    fifo_priority: int | None = None      # SCHED_FIFO priority 1-99 when permitted, else a log line
    process_fifo_priority: int | None = None  # SCHED_FIFO for the daemon's other threads, zenoh's
                                          # included (set before the session opens); below
                                          # fifo_priority
    spin_s: float = 0.0                   # busy-wait this long before each deadline (0 = pure sleep)
    cpu_latency_us: int | None = None     # hold the CPUs' wake-up latency at this (PM QoS,
                                          # /dev/cpu_dma_latency) while the daemon runs
    feedback_wait_s: float = 1e-4         # realtime: wait for the answer to the previous SYNC
                                          # until this long after the deadline, then go on
    gil_switch_s: float = 1e-4            # sys.setswitchinterval: how long another thread may
                                          # hold the GIL before the loop thread gets it


@dataclass(frozen=True, slots=True)
class ZenohConfig:
    """None = not given: over ``config_file`` the file's value stays, else the default applies."""
    mode: str | None = None               # "peer" (default) | "client" (behind a router)
    listen: tuple[str, ...] | None = None  # default (): listen nowhere
    connect: tuple[str, ...] | None = None  # default ()
    multicast_scouting: bool | None = None  # default off: never talk to the host's network
    config_file: str | None = None        # a zenoh JSON5 config (auth, TLS, ACL); keys above override it
    connect_timeout_s: float = 5.0        # no endpoint answers within this: the start fails, loudly
    allow_insecure: bool = False          # accept non-loopback endpoints without authentication


@dataclass(frozen=True, slots=True)
class StreamConfig:
    telemetry_batch: int = 50             # samples per Telemetry message (the protocol's N)
    estimates_rate_hz: float = 100.0
    status_rate_hz: float = 10.0
    queue_size: int = 1024                # publisher queue (items); full = dropped and counted


@dataclass(frozen=True, slots=True)
class DriveConfig:
    backend: str = "inprocess"            # "inprocess" | "zenoh" | "can"
    interface: str = "virtual"            # can: any python-can interface name
    channel: str = "arcdrive"             # can: bus channel (can0, a virtual bus name, a group)
    port: int | None = None               # can/udp_multicast: UDP port
    node_id: int = 1                      # can: CiA 402 node id 1-127
    faults: FaultPlan | None = None       # [drive.faults]: injected link faults (tests, soak)


@dataclass(frozen=True, slots=True)
class SafetyConfig:
    stroke_min_m: float = -0.19           # soft stroke, checked on y and on every trajectory
    stroke_max_m: float = 0.19
    u_limit_v: float = 10.0               # |u| saturation
    watchdog_s: float = 0.05              # no fresh feedback for this long: FEEDBACK_WATCHDOG
    tracking_error_max_m: float = 1e-3    # |e| beyond this while closed: TRACKING_ERROR
    v_max_m_s: float = 2.0                # moves above this are INFEASIBLE
    a_max_m_s2: float = 50.0
    omega_max_rad_s: float = 200.0        # sinusoids faster than this are INFEASIBLE
    stop_decel_m_s2: float = 5.0          # deceleration of Stop (harder, ≤ a_max, near the stroke)


@dataclass(frozen=True, slots=True)
class MotionConfig:
    sine_ramp_s: float = 1.0              # amplitude ramp of a Sinusoid (law/PAPER.md item 8)
    start_tolerance_m: float = 1e-3       # a sinusoid must start within this of y_d


@dataclass(frozen=True, slots=True)
class AxisConfig:
    name: str
    law: str = "DCARC1"
    law_gains: Mapping[str, Any] = field(default_factory=dict)  # [axes.<n>.law]: that law's gains
    extensions_file: str | None = None    # law extensions persist here (None: nowhere)
    record_path: str | None = None        # a recording series: a new .arrow/.csv file per start
    record_rotate_mb: float = 256.0       # a new segment file once the current one is this big
    record_keep: int = 20                 # files of the series kept; the oldest are deleted
    drive: DriveConfig = field(default_factory=DriveConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)


@dataclass(frozen=True, slots=True)
class DaemonConfig:
    axes: tuple[AxisConfig, ...]
    loop: LoopConfig = field(default_factory=LoopConfig)
    zenoh: ZenohConfig = field(default_factory=ZenohConfig)
    stream: StreamConfig = field(default_factory=StreamConfig)

    def axis(self, name: str) -> AxisConfig:
        return next(a for a in self.axes if a.name == name)
