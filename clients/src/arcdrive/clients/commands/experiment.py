"""``arcdrive experiment paper|close-loop|twin-check``: experiments on the twin (composition lives in
``arcdrive.clients.compose``; this module only parses arguments and prints)."""
from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

from arcdrive.clients.api.cli_args import positive_float
from arcdrive.twin.config import EFFECT_KINDS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("experiment", help="run experiments on the twin")
    kinds = p.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    paper = kinds.add_parser("paper", help="every comparison of the paper's Sec. 5.3")
    paper.add_argument("--json", action="store_true", help="print one JSON object instead of tables")
    paper.add_argument("--out", type=Path, help="write PNG plots of errors and estimates here")
    paper.add_argument("--scenario", action="append", choices=["sine_loaded", "sine_unloaded", "p2p_fast", "p2p_slow"],
                       help="run only these scenarios (repeatable; default all)")
    paper.add_argument("--sine-duration-s", type=positive_float, default=None, help="length of the sinusoid runs (10 s)")
    paper.set_defaults(func=_paper)
    loop = kinds.add_parser("close-loop", help="run DCARC1 with undeclared effects, analyze, add what was found, rerun",
                            epilog=effect_keys_help(), formatter_class=argparse.RawDescriptionHelpFormatter)
    loop.add_argument("--effect", action="append", default=[], metavar="KIND:key=value,...",
                      help="an undeclared twin effect, e.g. position_periodic:period_m=0.0237,amplitude_v=0.01 "
                           "(repeatable; kinds and keys below)")
    loop.add_argument("--duration-s", type=positive_float, default=10.0, help="length of each run (10 s)")
    loop.add_argument("--json", action="store_true", help="print one JSON object")
    loop.add_argument("--keep", type=Path, help="keep the recording of the first run in this folder")
    loop.set_defaults(func=_close_loop)
    check = kinds.add_parser("twin-check", help="record the sinusoid through the daemon's loop (lockstep), "
                             "build a twin from the recording, replay it under the same law")
    check.add_argument("--out", type=Path, default=Path("out/twin-check"),
                       help="folder for the recording, the daemon config, the twins and the plots (out/twin-check)")
    check.add_argument("--json", action="store_true", help="print one JSON object")
    check.set_defaults(func=_twin_check)


def effect_keys_help() -> str:
    """Each effect kind with the keys it takes, [optional] ones in brackets, from the twin's
    effect classes themselves (the keys are their fields)."""
    lines = ["effect kinds and their keys ([optional]; units in the names):"]
    for kind, cls in EFFECT_KINDS.items():
        keys = [f.name if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
                else f"[{f.name}]" for f in dataclasses.fields(cls)]
        lines.append(f"  {kind:<20}{' '.join(keys)}")
    return "\n".join(lines)


def _paper(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.paper import run_paper
    from arcdrive.clients.compose.table import format_results

    results, runs = run_paper(args.sine_duration_s, args.scenario)
    if args.out:
        from arcdrive.clients.compose.plots import write_plots
        from arcdrive.clients.compose.scenarios import paper_scenarios
        from arcdrive.clients.compose.truth import true_theta

        truths = {name: true_theta(s.params) for name, s in paper_scenarios().items()}
        results["plots"] = [str(p) for p in write_plots(runs, args.out, truths)]
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        print(format_results(results))
        for path in results.get("plots", []):
            print(f"plot: {path}")
    bounds_ok = all(r["theta_within_bounds"] is not False for s in results["scenarios"].values() for r in s.values())
    return 0 if bounds_ok else 1


def _close_loop(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.close_loop import run_close_loop
    from arcdrive.clients.compose.table import format_close_loop

    if args.keep:
        args.keep.mkdir(parents=True, exist_ok=True)
    result = run_close_loop(args.effect, args.duration_s, workdir=args.keep).to_dict()
    print(json.dumps(result, indent=2) if args.json else format_close_loop(result))
    return 0 if result["after"]["theta_within_bounds"] else 1


def _twin_check(args: argparse.Namespace) -> int:
    from arcdrive.clients.compose.replay.plots import write_plots
    from arcdrive.clients.compose.twin_check import check

    c = check(args.out)
    doc = c.result.to_dict() | {"recording": str(c.recording), "twin": str(c.twin), "baseline": str(c.base),
                                "daemon_config": str(c.daemon_config),
                                "plots": [str(p) for p in write_plots(c.result, args.out)]}
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    tw, rg = doc, doc["rigid"]
    print(f"recorded {doc['samples']} samples through the daemon's loop (lockstep): {c.recording}")
    print(f"twin from that recording alone: {c.twin} (base fit: {c.base})")
    print(f"{'replay under ' + doc['controller']:<40}{'twin':>10}{'base fit':>10}")
    print(f"{'tracking-error correlation':<40}{tw['tracking_error_correlation']:>10.3f}{rg['tracking_error_correlation']:>10.3f}")
    print(f"{'L2[e] replayed (µm)':<40}{tw['L2e_replayed_um']:>10.3f}{rg['L2e_replayed_um']:>10.3f}")
    print(f"{'L2[e] recorded (µm)':<40}{tw['L2e_recorded_um']:>10.3f}")
    for path in doc["plots"]:
        print(f"plot: {path}")
    return 0
