"""``arcdrive demo``: the main job. Twin (with undeclared effects) and daemon as processes on
loopback, a client that monitors to rerun and tells the story: run 1 recorded, analyzed, the
running law augmented with what was found, run 2 recorded; indices before and after."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from arcdrive.clients.api.cli_args import positive_float

DEFAULT_OUT = {"lockstep": "out/demo", "realtime": "out/demo-realtime"}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="the main job: twin, daemon and client on loopback")
    p.add_argument("--out", type=Path, default=None,
                   help="where files go (default: out/demo for lockstep, out/demo-realtime for "
                        "realtime, so that neither overwrites the other)")
    p.add_argument("--clock", choices=["realtime", "lockstep"], default="lockstep",
                   help="lockstep (default): the twin advances one T_s per command with no "
                        "delay (runs repeat to the digit unless an undeclared effect depends on "
                        "time, as the demo's 37 Hz force does, or a cycle missed its answer: "
                        "the loop line counts them); realtime: the service as deployed "
                        "(on a 2-core machine it does not yet hold the demo's 10 µm window: "
                        "BENCHMARKS.md)")
    p.add_argument("--sine-duration-s", type=positive_float, default=10.0, help="length of the sinusoid (10 s)")
    p.add_argument("--json", action="store_true", help="print one JSON object at the end")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.demo import run_demo, tracking_verdict
    from arcdrive.clients.compose.demo_summary import format_demo
    from arcdrive.clients.compose.story_table import format_story

    out = args.out or Path(DEFAULT_OUT[args.clock])
    result = run_demo(out, args.clock, args.sine_duration_s)
    result["tracking"] = verdict = tracking_verdict(result)
    print(json.dumps(result, indent=2) if args.json else format_demo(result) + format_story(result))
    if not verdict["ok"]:
        print(verdict_line(verdict), flush=True)
        return 1
    return 0


def verdict_line(verdict: dict) -> str:
    """The lost-tracking line: e_M of each trajectory against the window, in µm, and any run
    that ended early, with what ended it."""
    parts = ", ".join(f"{name} {'not run' if v is None else f'{v:.1f} µm'}"
                      for name, v in verdict["e_M_um"].items())
    ended = "".join(f"; {text}" for text in verdict.get("ended_early", ()))
    return (f"TRACKING LOST: e_M {parts}, against the demo's window of "
            f"{verdict['threshold_um']:g} µm{ended}")
