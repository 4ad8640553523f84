"""``arcdrive demo``: the main job. Twin and daemon as processes on loopback, a client that
records, monitors to rerun, and commands the paper's sinusoid then a point-to-point move."""
from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="the main job: twin, daemon and client on loopback")
    p.add_argument("--out", type=Path, default=Path("out/demo"), help="where files go (out/demo)")
    p.add_argument("--clock", choices=["lockstep", "realtime"], default="lockstep",
                   help="lockstep repeats exactly (default); realtime runs both on their own clocks")
    p.add_argument("--sine-duration-s", type=float, default=10.0, help="length of the sinusoid (10 s)")
    p.add_argument("--json", action="store_true", help="print one JSON object at the end")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.demo import run_demo
    from arcdrive.clients.compose.table import format_demo

    result = run_demo(args.out, args.clock, args.sine_duration_s)
    print(json.dumps(result, indent=2) if args.json else format_demo(result))
    return 0 if result["sine"] and result["p2p"] else 1
