"""``arcdrive experiment paper|close-loop``: experiments on the twin (composition lives in
``arcdrive.clients.compose``; this module only parses arguments and prints)."""
from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("experiment", help="run experiments on the twin")
    kinds = p.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    paper = kinds.add_parser("paper", help="every comparison of the paper's Sec. 5.3")
    paper.add_argument("--json", action="store_true", help="print one JSON object instead of tables")
    paper.add_argument("--out", type=Path, help="write PNG plots of errors and estimates here")
    paper.add_argument("--scenario", action="append", choices=["sine_loaded", "sine_unloaded", "p2p_fast", "p2p_slow"],
                       help="run only these scenarios (repeatable; default all)")
    paper.add_argument("--sine-duration-s", type=float, default=None, help="length of the sinusoid runs (10 s)")
    paper.set_defaults(func=_paper)
    try:
        from arcdrive.clients.compose import close_loop
    except ImportError:
        return
    close_loop.register(kinds)


def _paper(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.paper import run_paper
    from arcdrive.clients.compose.table import format_results

    results, runs = run_paper(args.sine_duration_s, args.scenario)
    if args.out:
        from arcdrive.clients.compose.plots import write_plots

        results["plots"] = [str(p) for p in write_plots(runs, args.out)]
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        print(format_results(results))
        for path in results.get("plots", []):
            print(f"plot: {path}")
    bounds_ok = all(r["theta_within_bounds"] is not False for s in results["scenarios"].values() for r in s.values())
    return 0 if bounds_ok else 1
