"""The CAN rig shared by the in-process test and the private-namespace run: the twin as a
virtual CiA 402 drive and the daemon's CAN link on one python-can bus, a sinusoid in lockstep.

Run as a script (inside ``unshare -n``) it prints one JSON line with the results.
"""
from __future__ import annotations

import json
import socket
import sys
import threading
import time

import can
import numpy as np

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import DriveState
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.service.config import load_config
from arcdrive.service.daemon.app import Daemon
from arcdrive.clients.compose.metrics import indices
from arcdrive.service.streaming.publisher import MemorySink
from arcdrive.twin import Stage
from arcdrive.twin.node.can_node import CanTwinNode
from arcdrive.twin.node.drive import VirtualDrive


class WalkingDrive(VirtualDrive):
    """The twin's drive, remembering every state it passed through."""

    def __init__(self, stage):
        super().__init__(stage)
        self.walk = [self.state]

    def command(self, cmd, elements=None):
        super().command(cmd, elements)
        if self.state is not self.walk[-1]:
            self.walk.append(self.state)


def send_stray(group: str, port: int, count: int, every_s: float) -> threading.Thread:
    """``count`` datagrams to the bus's multicast group that are no CAN frame (another
    program's on the same group and port), ``every_s`` apart, from a thread."""
    def stray():
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
            for k in range(count):
                time.sleep(every_s)
                s.sendto(b"\x01\x02 not a frame %d" % k, (group, port))
    thread = threading.Thread(target=stray, daemon=True)
    thread.start()
    return thread


def run(interface: str, channel: str, port: int | None, duration_s: float, zenoh_port: int,
        clock: str = "lockstep", sdo_check=None, on_start=None, wait_s: float = 120.0,
        stray: int = 0) -> dict:
    """``on_start(daemon)``: called once the daemon runs (a test's fault, for instance);
    ``stray``: datagrams that are no frame sent to udp_multicast's group during the run."""
    extra = {"port": port} if port is not None else {}
    drive_cfg = {"backend": "can", "interface": interface, "channel": channel, **extra}
    cfg = load_config({"loop": {"clock": clock},
                       "zenoh": {"listen": [f"tcp/127.0.0.1:{zenoh_port}"]},
                       "stream": {"queue_size": 100000}, "axes": {"x": {"drive": drive_cfg}}})
    drive = WalkingDrive(Stage())
    sink = MemorySink()
    n = round(duration_s / cfg.loop.period_s)
    with CanTwinNode(can.Bus(interface=interface, channel=channel, **extra), drive, 1) as node:
        node_horizons = node.horizons
        d = Daemon(cfg, sinks=[sink]).start()
        try:
            if on_start is not None:
                on_start(d)
            if stray:
                send_stray(channel, port, stray, 0.05)
            d.submit("x", m.Enable(), 1)
            d.submit("x", m.Sinusoid(0.05, 4.0, 0.0, duration_s), 2)
            done = sink.wait_for(lambda s: sum(1 for t in s.of("telemetry") for x in t.samples
                                               if x.flags & F.TRAJECTORY_ACTIVE) >= n, wait_s)
            sdo = sdo_check() if sdo_check is not None else None
        finally:
            report = d.stop()
        run_ = [x for t in sink.of("telemetry") for x in t.samples
                if x.flags & F.TRAJECTORY_ACTIVE][:n]
        idx = indices(np.array([x.t_s for x in run_]), np.array([x.e_m for x in run_]),
                      np.array([x.u_v for x in run_])).as_dict() if len(run_) > 2 else None
        core = d.core("x")
        rows = [x for t in sink.of("telemetry") for x in t.samples]
        return {"done": done, "walk": [s.name for s in drive.walk], "indices": idx,
                "active_rows": len(run_), "rows": len(rows), "n": n,
                "restarted": core.restarted_segments,
                "split": core.exchange_split, "samples_lost": core.lost_samples,
                "own_stop_samples": core.own_stop_samples, "faults": int(core.faults),
                "counters": d.loop.axes[0].link.counters(), "drive_split": drive.split,
                "faults_raised": [(e.kind.name, e.t_s, e.text) for e in sink.of("events")
                                  if e.kind.name != "COMMAND_ACCEPTED"],
                "final_state": drive.state.name, "last_u_V": drive.last_applied_V,
                "syncs": drive.syncs, "rate_hz": report.rate_hz, "sdo": sdo,
                "drive_law": None if drive.law is None else {
                    "overtaken": drive.law.overtaken, "discontinuous": drive.law.discontinuous},
                "drive_bus_errors": node.bus_errors,
                "drive_horizons": {"malformed": node_horizons.malformed,
                                   "incomplete": node_horizons.incomplete,
                                   "unfilled": node_horizons.unfilled}}


if __name__ == "__main__":
    port, zport = int(sys.argv[1]), int(sys.argv[2])
    stray = int(sys.argv[4]) if len(sys.argv) > 4 else 0
    result = run("udp_multicast", "239.74.163.2", port, float(sys.argv[3]), zport, stray=stray)
    assert DriveState.OPERATION_ENABLED.name in result["walk"]
    print(json.dumps(result))
