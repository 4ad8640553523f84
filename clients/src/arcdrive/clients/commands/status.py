"""``arcdrive status``: ask a running daemon's queryable for its status (and more).

    arcdrive status [--config] [--estimates] [--json]

Always lists the law extensions the axis runs (``arcdrive augment``). "missed feedback" counts
the rows, since the drive first answered, whose answer was not in by the deadline that needed
it: exactly a recording's FEEDBACK_STALE rows that are not NO_POSITION (protocol/README.md,
"What a row's position is").

A typed error reply prints its Reason and exits 3; no reply in --timeout-s exits 4.
"""
from __future__ import annotations

import argparse
import json

from arcdrive.protocol.enums import ControlLaw, DriveState, Fault
from arcdrive.protocol.errors import ArcdriveError, CommandRejected
from arcdrive.protocol.extensions_toml import to_dicts
from arcdrive.protocol.messages import BasisSpec, ConfigReply, Estimates, Status
from arcdrive.clients.units import duration_text, unit_text
from arcdrive.clients.api.cli_args import EXIT_OK, add_connection_args, client_from_args, exit_code_of
from arcdrive.clients.commands import command_parser


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = command_parser(subparsers, "status", "print a running daemon's status", __doc__)
    parser.add_argument("--config", action="store_true", help="also print the daemon's config")
    parser.add_argument("--estimates", action="store_true", help="also print θ̂ with its bounds")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead")
    add_connection_args(parser)
    parser.set_defaults(func=run)


def status_dict(s: Status) -> dict:
    return {"t_s": s.t_s, "state": DriveState(s.state).name, "faults": _faults(s.faults),
            "law": ControlLaw(s.law).name, "period_s": s.stats.period_s,
            "jitter_s": s.stats.jitter_s, "overruns": s.stats.overruns,
            "missed_feedback": s.stats.missed_feedback, "cycles": s.stats.cycles,
            "daemon_id": f"{s.daemon_id:016x}"}


def _faults(faults: Fault) -> list[str]:
    return [f.name for f in Fault if f and f in Fault(faults)]


def text_lines(s: Status, config: ConfigReply | None, est: Estimates | None,
               extensions: tuple[BasisSpec, ...] | None = None) -> list[str]:
    d = status_dict(s)
    cure = " (once the cause is gone: arcdrive control clear-fault)" if d["faults"] else ""
    lines = [f"state {d['state']}, law {d['law']}, faults {', '.join(d['faults']) or 'none'}{cure}",
             f"loop: t = {s.t_s:.4f} s, {s.stats.cycles} cycles, mean cycle period "
             f"{duration_text(s.stats.period_s)} (a cycle is one exchange with the drives: "
             "every loop.split_every SYNCs once split), largest period deviation "
             f"{duration_text(s.stats.jitter_s)} (wall clock), {s.stats.overruns} overruns, "
             f"{s.stats.missed_feedback} missed feedback (answers not in by the deadline that "
             "needed them, since the drive first answered: a recording's FEEDBACK_STALE rows)",
             f"answered by daemon {d['daemon_id']} (changes with every daemon start)"]
    if extensions is not None:
        from arcdrive.clients.commands.augment import describe_lines
        lines.append(f"law extensions: {len(extensions) or 'none'}"
                     + (" (arcdrive augment)" if extensions else ""))
        lines += describe_lines(extensions)
    if config is not None:
        lines += [f"  {e.key} = {e.value:g} {unit_text(e.unit)}".rstrip() for e in config.entries]
    if est is not None:
        lines += [f"  θ̂ {e.name:<8} = {e.value:+.6g} {unit_text(e.unit):<10} in [{e.min:+.6g}, {e.max:+.6g}]"
                  for e in est.theta]
    return lines


def run(args: argparse.Namespace) -> int:
    try:
        with client_from_args(args) as drive:
            status = drive.status()
            extensions = _extensions(drive)
            config = drive.config() if args.config else None
            est = drive.estimates() if args.estimates else None
    except ArcdriveError as err:
        return exit_code_of("status", err)
    if args.json:
        out = {"axis": args.axis, "status": status_dict(status),
               "law_extensions": None if extensions is None else to_dicts(extensions)}
        if config is not None:
            out["config"] = {e.key: {"value": e.value, "unit": e.unit} for e in config.entries}
        if est is not None:
            out["estimates"] = {"t_s": est.t_s, "theta": [
                {"name": e.name, "unit": e.unit, "value": e.value, "min": e.min, "max": e.max}
                for e in est.theta]}
        print(json.dumps(out))
    else:
        print(f"axis {args.axis}: " + "\n".join(text_lines(status, config, est, extensions)))
    return EXIT_OK


def _extensions(drive) -> tuple[BasisSpec, ...] | None:
    """The set the axis runs; None from a daemon that does not answer this query."""
    try:
        return drive.extensions()
    except CommandRejected:
        return None
