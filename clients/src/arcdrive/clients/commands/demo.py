"""``arcdrive demo``: the main job. Until the networked service lands this runs the paper's
experiments on the twin in one process and writes their plots."""
from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="the main job")
    p.add_argument("--out", type=Path, default=Path("out/demo"), help="where plots go (out/demo)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.paper import run_paper
    from arcdrive.clients.compose.plots import write_plots
    from arcdrive.clients.compose.table import format_results

    results, runs = run_paper()
    print(format_results(results))
    for path in write_plots(runs, args.out):
        print(f"plot: {path}")
    return 0
