"""The keys of the twin node's [node] table and its [node.zenoh] and [node.can] sub-tables,
each declared once with ``setting`` (default, range, meaning; the unit is the name's suffix).
``parse_node`` (``app``) reads every number through them; ``NodeConfig`` is what it makes.
``TABLES`` adds the plant's tables (``arcdrive.twin.config.TABLES``): the whole file."""
from __future__ import annotations

from dataclasses import dataclass

from arcdrive.runtime.settings import setting
from arcdrive.twin import config


@dataclass(frozen=True, slots=True)
class NodeTable:
    """[node]"""
    axis: str = setting("x", "the protocol's <axis> this twin answers for")
    transport: str = setting("zenoh", "zenoh, or can (a virtual CiA 402 drive)")
    x0_m: float = setting(0.0, "initial position", lo=-10.0, hi=10.0)
    fifo_priority: int | None = setting(None, "SCHED_FIFO for the node's threads (zenoh's too) "
                                        "when permitted", lo=1, hi=99)
    cpu_latency_us: int | None = setting(None, "hold every CPU's wake-up latency at this while "
                                         "serving (/dev/cpu_dma_latency)", lo=0, hi=1_000_000)
    gil_switch_s: float = setting(1e-4, "sys.setswitchinterval: how long another thread may hold "
                                  "the GIL before the safety input's or the answer's gets it",
                                  lo=1e-6, hi=0.1)


@dataclass(frozen=True, slots=True)
class NodeZenohTable:
    """[node.zenoh]: a key not given is the config_file's value, else zenoh's default."""
    mode: str | None = setting(None, "peer (default) or client (behind a router)")
    listen: tuple[str, ...] | None = setting(None, "endpoints to listen on (default: none)")
    connect: tuple[str, ...] | None = setting(None, "endpoints to connect to (default: none)")
    multicast_scouting: bool | None = setting(None, "default off: never talk to the host's network")
    config_file: str | None = setting(None, "a zenoh JSON5 config (auth, TLS); the keys above "
                                      "override it")
    connect_timeout_s: float = setting(5.0, "no endpoint answers within this: the twin fails to "
                                       "start", lo=0.0, hi=3600.0, lo_open=True)
    allow_insecure: bool = setting(False, "accept non-loopback endpoints without authentication")


@dataclass(frozen=True, slots=True)
class NodeCanTable:
    """[node.can]"""
    interface: str = setting("virtual", "any python-can interface")
    channel: str = setting("arcdrive", "the bus channel")
    port: int | None = setting(None, "udp_multicast only: the UDP port", lo=1, hi=65535)
    node_id: int = setting(1, "the CiA 402 node id", lo=1, hi=127)
    safety_input: bool = setting(False, "also take the axis's drive/safety key over zenoh "
                                 "([node.zenoh]), as a drive's safety input wired apart from "
                                 "the bus: a stalled master delays no stop")


# Every table of the file ``arcdrive twin --config`` reads: these, then the plant's own.
TABLES: dict[str, type] = {"node": NodeTable, "node.zenoh": NodeZenohTable, "node.can": NodeCanTable,
                           **config.TABLES}
