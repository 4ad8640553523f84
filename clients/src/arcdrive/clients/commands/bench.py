"""``arcdrive bench``: print the cost figures (``--json`` for one object)."""
from __future__ import annotations

import argparse
import json
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="controller step cost, twin real-time factor, codecs")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--markdown", action="store_true", help="print the rows of BENCHMARKS.md's tables")
    p.add_argument("--quick", action="store_true", help="fewer samples (a smoke run, not for the record)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.bench import run_all
    from arcdrive.clients.compose.bench_markdown import format_markdown
    from arcdrive.clients.compose.bench_report import format_bench

    if args.json and args.markdown:
        print("arcdrive bench: --json and --markdown are two forms of one output; give one of them", file=sys.stderr)
        return 2
    figures = run_all(quick=args.quick)
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        print(format_markdown(figures) if args.markdown else format_bench(figures))
    return 0
