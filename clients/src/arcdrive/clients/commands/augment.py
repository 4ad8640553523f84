"""``arcdrive augment``: add what the analyzer found to a running daemon's law.

    arcdrive analyze run.csv --columns … --json > analysis.json
    arcdrive augment analysis.json [--axis x]      # its "law_extensions"
    arcdrive augment extensions.toml               # or [[extensions]] tables
    arcdrive augment --clear                       # back to the paper's regressor

The daemon accepts the set while the axis is disabled or holding position (a running
trajectory: BUSY; a PID: UNSUPPORTED; exit 3), replaces the one it ran, and keeps it across
restarts. ``arcdrive status`` lists the set running.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from arcdrive.clients.api.cli_args import (
    EXIT_ERROR, EXIT_OK, add_connection_args, client_from_args, exit_code_of)
from arcdrive.protocol.errors import ArcdriveError, ConfigError
from arcdrive.protocol.extensions_toml import from_tables
from arcdrive.protocol.messages import BasisSpec
from arcdrive.runtime.tomlfile import read_toml
from arcdrive.clients.commands import command_parser


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(subparsers, "augment", "send the analyzer's law extensions to a daemon",
                       __doc__)
    p.add_argument("source", nargs="?", metavar="ANALYSIS",
                   help="`arcdrive analyze --json` output, or a TOML file of [[extensions]]")
    p.add_argument("--clear", action="store_true", help="remove every law extension")
    add_connection_args(p)
    p.set_defaults(func=run)


def read_specs(source: str) -> tuple[BasisSpec, ...]:
    """The law extensions in an analysis JSON (``law_extensions``) or a TOML file."""
    path = Path(source)
    if path.suffix == ".toml":
        return from_tables(read_toml(path, "extensions file").get("extensions", []),
                           f"{path}: extensions")
    try:
        doc = json.loads(path.read_text())
    except OSError as err:
        raise ConfigError(f"{path}: {err.strerror}; give the file `arcdrive analyze --json` "
                          "wrote, or a TOML file of [[extensions]]") from None
    except json.JSONDecodeError as err:
        raise ConfigError(f"{path} is not JSON ({err.msg}, line {err.lineno}); give the output "
                          "of `arcdrive analyze --json`, or a .toml file of [[extensions]]") from None
    if not isinstance(doc, dict) or "law_extensions" not in doc:
        raise ConfigError(f"{path} holds no law_extensions; it must be the output of "
                          "`arcdrive analyze … --json`")
    return from_tables(doc["law_extensions"], f"{path}: law_extensions")


def describe_lines(specs: tuple[BasisSpec, ...]) -> list[str]:
    from arcdrive.service.law.extensions import describe, names
    return [f"  {name:<16} {describe(s)}: θ0 = {s.theta0:+.4g} {unit} in "
            f"[{s.theta_min:+.4g}, {s.theta_max:+.4g}], Γ = {s.rate:.4g}"
            for (name, unit), s in zip(names(specs), specs)]


def run(args: argparse.Namespace) -> int:
    if args.clear == (args.source is not None):
        print("arcdrive augment: give ANALYSIS (a file) or --clear, not both and not neither",
              file=sys.stderr)
        return 2
    try:
        specs = () if args.clear else read_specs(args.source)
    except ConfigError as err:
        print(f"arcdrive augment: {err}", file=sys.stderr)
        return EXIT_ERROR
    if not specs and not args.clear:
        print(f"arcdrive augment: {args.source} holds no law extensions (the analysis found "
              "nothing the law can take); nothing sent")
        return EXIT_OK
    try:
        with client_from_args(args) as drive:
            drive.augment(specs)
    except ArcdriveError as err:
        return exit_code_of("augment", err)
    if args.clear:
        print(f"axis {args.axis}: law extensions cleared")
    else:
        print(f"axis {args.axis}: {len(specs)} law extension column(s) accepted and kept:")
        print("\n".join(describe_lines(specs)))
    return EXIT_OK
