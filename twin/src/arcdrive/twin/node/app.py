"""``arcdrive twin --config twin.toml``: the twin's own TOML (stage, friction, ripple, options,
effects: see ``arcdrive.twin.config``) plus a [node] table saying how it is served:

    [node]
    axis = "x"                     # the protocol's <axis>
    transport = "zenoh"            # or "can"
    x0_m = 0.0                     # initial position
    fifo_priority = 10             # optional: SCHED_FIFO for the node's threads (zenoh's too),
                                   # so the answer to each SYNC waits for no other process
    cpu_latency_us = 0             # optional: hold every CPU's wake-up latency at this while
                                   # serving (/dev/cpu_dma_latency; not permitted: a log line)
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

The twin has no clock of its own: every drive command is the daemon's SYNC, and says whether
the cycle is synchronous (real time) or lockstep, so the twin follows the daemon's
``loop.clock`` (``arcdrive.protocol.can.cyclic``). Undeclared effects are configured here
only, never in the daemon's config.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from arcdrive.protocol import keys, realtime
from arcdrive.protocol.runtime.tomlfile import read_toml
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.runtime.zenoh_settings import check_exposure, zenoh_settings
from arcdrive.twin.config import load_twin_config
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.params import StageParams
from arcdrive.twin.effects import Effects
from arcdrive.twin.stage import Stage

_NODE_KEYS = {"axis", "transport", "x0_m", "fifo_priority", "cpu_latency_us", "zenoh", "can"}
_ZENOH_KEYS = {"mode", "listen", "connect", "multicast_scouting", "config_file",
               "connect_timeout_s", "allow_insecure"}
_CAN_KEYS = {"interface", "channel", "port", "node_id"}


@dataclass(frozen=True, slots=True)
class NodeConfig:
    axis: str = "x"
    transport: str = "zenoh"
    x0_m: float = 0.0
    fifo_priority: int | None = None       # SCHED_FIFO for the node's threads, zenoh's included
    cpu_latency_us: int | None = None      # PM QoS CPU wake-up latency held while serving
    zenoh_mode: str | None = None          # None = not given ("peer", or the config file's)
    listen: tuple[str, ...] | None = None
    connect: tuple[str, ...] | None = None
    multicast_scouting: bool | None = None
    zenoh_config_file: str | None = None
    connect_timeout_s: float = 5.0
    allow_insecure: bool = False
    can_interface: str = "virtual"
    can_channel: str = "arcdrive"
    can_port: int | None = None
    node_id: int = 1


def _table(data: Any, where: str, accepted: set[str]) -> dict:
    if not isinstance(data, dict):
        raise ConfigError(f"{where} = {data!r}; a table is required")
    for k in data:
        if k not in accepted:
            raise ConfigError(f"{where}.{k} is not a known key; accepted: {', '.join(sorted(accepted))}")
    return data


def _choice(t: dict, where: str, key: str, accepted: tuple, default: Any) -> Any:
    v = t.get(key, default)
    if v not in accepted:
        raise ConfigError(f"{where}.{key} = {v!r}; accepted: {', '.join(map(repr, accepted))}")
    return v


def _strings(t: dict, where: str, key: str) -> tuple[str, ...] | None:
    if key not in t:
        return None
    v = t[key]
    if not isinstance(v, list) or not all(isinstance(s, str) and s for s in v):
        raise ConfigError(f"{where}.{key} = {v!r}; a list of endpoint strings is accepted")
    return tuple(v)


def parse_node(data: Any) -> NodeConfig:
    if isinstance(data, dict) and "clock" in data:
        raise ConfigError(f"node.clock = {data['clock']!r} is no longer a key: the twin follows "
                          "the daemon's loop.clock (each drive command says lockstep or "
                          "synchronous); remove it")
    n = _table(data, "node", _NODE_KEYS)
    z = _table(n.get("zenoh", {}), "node.zenoh", _ZENOH_KEYS)
    c = _table(n.get("can", {}), "node.can", _CAN_KEYS)
    axis = keys.check_axis(n.get("axis", "x"))
    x0 = n.get("x0_m", 0.0)
    if isinstance(x0, bool) or not isinstance(x0, (int, float)) or abs(x0) > 10:
        raise ConfigError(f"node.x0_m = {x0!r}; a number in [-10, 10] m is accepted")
    port, node_id = c.get("port"), c.get("node_id", 1)
    if port is not None and (not isinstance(port, int) or not 1 <= port <= 65535):
        raise ConfigError(f"node.can.port = {port!r}; an integer in [1, 65535] is accepted")
    if isinstance(node_id, bool) or not isinstance(node_id, int) or not 1 <= node_id <= 127:
        raise ConfigError(f"node.can.node_id = {node_id!r}; an integer in [1, 127] is accepted")
    for key in ("interface", "channel"):
        if not isinstance(c.get(key, "x"), str) or not c.get(key, "x"):
            raise ConfigError(f"node.can.{key} = {c.get(key)!r}; a non-empty string is accepted")
    fifo = n.get("fifo_priority")
    if fifo is not None and (isinstance(fifo, bool) or not isinstance(fifo, int)
                             or not 1 <= fifo <= 99):
        raise ConfigError(f"node.fifo_priority = {fifo!r}; an integer in [1, 99] is accepted")
    latency = n.get("cpu_latency_us")
    if latency is not None and (isinstance(latency, bool) or not isinstance(latency, int)
                                or not 0 <= latency <= 1_000_000):
        raise ConfigError(f"node.cpu_latency_us = {latency!r}; an integer in [0, 1000000] µs "
                          "is accepted")
    zenoh = _zenoh_keys(z)
    return NodeConfig(axis=axis, fifo_priority=fifo, cpu_latency_us=latency, transport=_choice(n, "node", "transport", ("zenoh", "can"), "zenoh"),
                      x0_m=float(x0), **zenoh,
                      can_interface=c.get("interface", "virtual"),
                      can_channel=c.get("channel", "arcdrive"), can_port=port, node_id=node_id)


def _zenoh_keys(z: dict) -> dict[str, Any]:
    w = "node.zenoh"
    for key in ("multicast_scouting", "allow_insecure"):
        if key in z and not isinstance(z[key], bool):
            raise ConfigError(f"{w}.{key} = {z[key]!r}; true or false is accepted")
    timeout = z.get("connect_timeout_s", 5.0)
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not 0 < timeout <= 3600:
        raise ConfigError(f"{w}.connect_timeout_s = {timeout!r}; a number in (0, 3600] s is accepted")
    path = z.get("config_file")
    if path is not None and (not isinstance(path, str) or not Path(path).is_file()):
        raise ConfigError(f"{w}.config_file = {path!r} does not exist; give a readable zenoh "
                          "JSON5 config file")
    flags = dict(zenoh_mode=_choice(z, w, "mode", ("peer", "client"), "peer") if "mode" in z else None,
                 listen=_strings(z, w, "listen"), connect=_strings(z, w, "connect"),
                 multicast_scouting=z.get("multicast_scouting"), zenoh_config_file=path,
                 connect_timeout_s=float(timeout), allow_insecure=z.get("allow_insecure", False))
    if path is None:                # with a file, the session checks the merged config
        check_exposure(zenoh_settings_of(NodeConfig(**flags)).get,
                       allow_insecure=flags["allow_insecure"], where=w)
    return flags


def zenoh_settings_of(node: NodeConfig) -> dict[str, Any]:
    """[node.zenoh] as zenoh config keys (``arcdrive.protocol.runtime.zenoh_settings``)."""
    return zenoh_settings(mode=node.zenoh_mode, listen=node.listen, connect=node.connect,
                          multicast_scouting=node.multicast_scouting,
                          connect_timeout_s=node.connect_timeout_s,
                          from_file=node.zenoh_config_file is not None)


def load_node_config(source: str | Path | dict) -> tuple[StageParams, Effects, NodeConfig]:
    data = read_toml(source, "twin config")
    node = parse_node(data.pop("node", {}))
    params, effects = load_twin_config(data)
    return params, effects, node


def _serve_quietly(stop: threading.Event, ready: threading.Event | None) -> None:
    gc_before = realtime.quiet_gc()       # no full collection stalls an answer
    try:
        if ready is not None:
            ready.set()
        stop.wait()
    finally:
        realtime.normal_gc(gc_before)


def serve(params: StageParams, effects: Effects, node: NodeConfig, stop: threading.Event,
          ready: threading.Event | None = None) -> VirtualDrive:
    """Serve until ``stop`` is set; ``ready`` is set once the node answers. Returns the drive."""
    drive = VirtualDrive(Stage(params, effects, x0_m=node.x0_m))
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
                ZenohTwinNode(session, node.axis, drive):
            _serve_quietly(stop, ready)
    else:
        import can

        from arcdrive.twin.node.can_node import CanTwinNode
        extra = {"port": node.can_port} if node.can_port is not None else {}
        with CanTwinNode(can.Bus(interface=node.can_interface, channel=node.can_channel, **extra),
                         drive, node.node_id):
            _serve_quietly(stop, ready)
