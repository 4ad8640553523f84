"""``arcdrive twin --config FILE.toml``: serve the twin over zenoh or as a virtual CAN drive."""
from __future__ import annotations

import argparse
import sys
import threading


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("twin", help="serve the digital twin (zenoh node or virtual CAN drive)")
    p.add_argument("--config", required=True, help="twin config (TOML) with a [node] table")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from arcdrive.runtime.stop_signals import StopSignals
    from arcdrive.twin.node.app import load_node_config, serve

    params, effects, node = load_node_config(args.config)
    stop, ready = threading.Event(), threading.Event()
    watcher = threading.Thread(target=lambda: ready.wait() and print(
        f"twin {node.axis} ready on {node.transport}", file=sys.stderr, flush=True), daemon=True)
    watcher.start()
    with StopSignals() as signals:
        signals.watch(stop.set)
        serve(params, effects, node, stop, ready)
    return 0
