"""``arcdrive soak --duration-s T [--json]``: real time with injected faults; report what held."""
from __future__ import annotations

import argparse
import json

from arcdrive.clients.api.cli_args import positive_float


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("soak", help="real-time run with injected faults; report what held")
    p.add_argument("--duration-s", type=positive_float, default=120.0, metavar="T", help="wall time, s")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.soak import format_report, run

    report = run(args.duration_s)
    print(json.dumps(report) if args.json else format_report(report), flush=True)
    return 0 if report["data_lost_samples"] == 0 else 1
