"""``arcdrive twin --config twin.toml``: the twin's own TOML (stage, friction, ripple, options,
effects: see ``arcdrive.twin.config``) plus a [node] table saying how it is served:

    [node]
    axis = "x"                     # the protocol's <axis>
    transport = "zenoh"            # or "can"
    x0_m = 0.0                     # initial position
    fifo_priority = 20             # optional: SCHED_FIFO for the node's threads (zenoh's too),
                                   # so the answer to each SYNC and a stop wait for no other
                                   # process (above the daemon's other threads, 10)
    cpu_latency_us = 0             # optional: hold every CPU's wake-up latency at this while
                                   # serving (/dev/cpu_dma_latency; not permitted: a log line)
    gil_switch_s = 0.0001          # sys.setswitchinterval: an E-stop arriving while the SYNC
                                   # thread computes waits at most this for the GIL (Python's
                                   # default, 5 ms, is twelve cycles)
    [node.zenoh]                   # every key optional; none given = peer, no endpoints
    mode = "peer"                  # or "client" (behind a router: routers do not broker peers)
    listen = ["tcp/127.0.0.1:17400"]
    connect = []
    multicast_scouting = false
    config_file = "twin.json5"     # a zenoh JSON5 config (auth, TLS); the keys above override it
    connect_timeout_s = 5.0        # no endpoint answers within this: the twin fails to start
    allow_insecure = false         # accept non-loopback endpoints without authentication
    [node.can]
    interface = "virtual"          # any python-can interface
    channel = "arcdrive"
    port = 43100                   # udp_multicast only
    node_id = 1
    safety_input = false           # true: also take drive/safety over [node.zenoh], the drive's
                                   # own safety input apart from the bus

The twin has no clock of its own: every drive command is the daemon's SYNC, and says whether
the cycle is synchronous (real time) or lockstep, so the twin follows the daemon's
``loop.clock`` (``arcdrive.protocol.can.cyclic``). Undeclared effects are configured here
only, never in the daemon's config.
"""
from __future__ import annotations

import contextlib
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from arcdrive.protocol import keys
from arcdrive.runtime import realtime
from arcdrive.runtime.tomlfile import read_toml
from arcdrive.protocol.errors import ConfigError, DriveFault
from arcdrive.runtime.settings import declared, read_numbers
from arcdrive.runtime.table import Table
from arcdrive.runtime.zenoh_settings import MODES, check_exposure, zenoh_settings
from arcdrive.twin.config import load_twin_config
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node.settings import NodeCanTable, NodeTable, NodeZenohTable
from arcdrive.twin.params import StageParams
from arcdrive.twin.effects import Effects
from arcdrive.twin.stage import Stage

_N, _Z, _C = declared(NodeTable), declared(NodeZenohTable), declared(NodeCanTable)


@dataclass(frozen=True, slots=True)
class NodeConfig:
    """The [node] tables as parsed; each default is its key's declaration (``node.settings``)."""
    axis: str = _N["axis"].default
    transport: str = _N["transport"].default
    x0_m: float = _N["x0_m"].default
    fifo_priority: int | None = None       # SCHED_FIFO for the node's threads, zenoh's included
    cpu_latency_us: int | None = None      # PM QoS CPU wake-up latency held while serving
    gil_switch_s: float = _N["gil_switch_s"].default
    zenoh_mode: str | None = None          # None = not given ("peer", or the config file's)
    listen: tuple[str, ...] | None = None
    connect: tuple[str, ...] | None = None
    multicast_scouting: bool | None = None
    zenoh_config_file: str | None = None
    connect_timeout_s: float = _Z["connect_timeout_s"].default
    allow_insecure: bool = _Z["allow_insecure"].default
    can_interface: str = _C["interface"].default
    can_channel: str = _C["channel"].default
    can_port: int | None = None
    node_id: int = _C["node_id"].default
    can_safety_input: bool = _C["safety_input"].default


def parse_node(data: Any) -> NodeConfig:
    if isinstance(data, dict) and "clock" in data:
        raise ConfigError(f"node.clock = {data['clock']!r} is no longer a key: the twin follows "
                          "the daemon's loop.clock (each drive command says lockstep or "
                          "synchronous); remove it")
    n = Table(data, "node")
    axis = keys.check_axis(n.text("axis", _N["axis"].default))
    transport = n.choice("transport", ("zenoh", "can"), _N["transport"].default)
    numbers = read_numbers(n, NodeTable)
    c = n.table("can")
    can = dict(can_interface=c.text("interface", _C["interface"].default),
               can_channel=c.text("channel", _C["channel"].default),
               can_safety_input=c.boolean("safety_input", _C["safety_input"].default),
               **{f"can_{k}" if k == "port" else k: v for k, v in read_numbers(c, NodeCanTable).items()})
    c.done()
    zenoh = _zenoh_keys(n.table("zenoh"))
    n.done()
    return NodeConfig(axis=axis, transport=transport, **numbers, **zenoh, **can)


def _zenoh_keys(z: Table) -> dict[str, Any]:
    path = z.optional_text("config_file")
    if path is not None and not Path(path).is_file():
        raise ConfigError(f"{z.key('config_file')} = {path!r} does not exist; give a readable zenoh "
                          "JSON5 config file")
    flags = dict(zenoh_mode=z.choice("mode", MODES, None),
                 listen=z.strings("listen", None), connect=z.strings("connect", None),
                 multicast_scouting=z.boolean("multicast_scouting", None), zenoh_config_file=path,
                 **read_numbers(z, NodeZenohTable),
                 allow_insecure=z.boolean("allow_insecure", _Z["allow_insecure"].default))
    z.done()
    if path is None:                # with a file, the session checks the merged config
        check_exposure(zenoh_settings_of(NodeConfig(**flags)).get,
                       allow_insecure=flags["allow_insecure"], where=z.where)
    return flags


def zenoh_settings_of(node: NodeConfig) -> dict[str, Any]:
    """[node.zenoh] as zenoh config keys (``arcdrive.runtime.zenoh_settings``)."""
    return zenoh_settings(mode=node.zenoh_mode, listen=node.listen, connect=node.connect,
                          multicast_scouting=node.multicast_scouting,
                          connect_timeout_s=node.connect_timeout_s,
                          from_file=node.zenoh_config_file is not None)


def load_node_config(source: str | Path | dict) -> tuple[StageParams, Effects, NodeConfig]:
    data = read_toml(source, "twin config")
    node = parse_node(data.pop("node", {}))
    params, effects = load_twin_config(data)
    return params, effects, node


FAILURE_POLL_S = 0.05   # how often serving looks whether its node failed


def _serve_quietly(stop: threading.Event, ready: threading.Event | None, node: Any,
                   axis: str) -> None:
    """Until ``stop``; DriveFault once ``node`` serves no more (``NodeFailure``)."""
    gc_before = realtime.quiet_gc()       # no full collection stalls an answer
    try:
        if ready is not None:
            ready.set()
        while not stop.wait(FAILURE_POLL_S):
            if node.failure is not None:
                raise DriveFault(f"twin {axis}: the node stopped serving: {node.failure}; its "
                                 "drive faulted (0 V). Restart the twin; the daemon's axis needs "
                                 "a ClearFault once it answers again")
    finally:
        realtime.normal_gc(gc_before)


def serve(params: StageParams, effects: Effects, node: NodeConfig, stop: threading.Event,
          ready: threading.Event | None = None) -> VirtualDrive:
    """Serve until ``stop`` is set; ``ready`` is set once the node answers. Returns the drive;
    DriveFault once the node serves no more (``NodeFailure``: its drive faulted first)."""
    drive = VirtualDrive(Stage(params, effects, x0_m=node.x0_m))
    sys.setswitchinterval(node.gil_switch_s)
    if node.fifo_priority is not None:     # before zenoh or canopen start their threads
        realtime.apply(None, node.fifo_priority)
    latency = realtime.hold_cpu_latency(node.cpu_latency_us)
    try:
        _serve_on(node, drive, stop, ready)
    finally:
        if latency is not None:
            latency.close()
    return drive


def _serve_on(node: NodeConfig, drive: VirtualDrive, stop: threading.Event,
              ready: threading.Event | None) -> None:
    if node.transport == "zenoh":
        from arcdrive.twin.node.zenoh_node import ZenohTwinNode, open_session
        with open_session(zenoh_settings_of(node), node.zenoh_config_file,
                          allow_insecure=node.allow_insecure, axis=node.axis) as session, \
                ZenohTwinNode(session, node.axis, drive) as served:
            _serve_quietly(stop, ready, served, node.axis)
    else:
        import can

        from arcdrive.twin.node.can_node import CanTwinNode
        extra = {"port": node.can_port} if node.can_port is not None else {}
        with contextlib.ExitStack() as stack:
            session = None
            if node.can_safety_input:
                from arcdrive.twin.node.zenoh_node import open_session
                session = stack.enter_context(open_session(
                    zenoh_settings_of(node), node.zenoh_config_file,
                    allow_insecure=node.allow_insecure, axis=node.axis))
            served = stack.enter_context(CanTwinNode(
                can.Bus(interface=node.can_interface, channel=node.can_channel, **extra),
                drive, node.node_id, safety=session, axis=node.axis))
            _serve_quietly(stop, ready, served, node.axis)
