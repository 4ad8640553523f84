"""``arcdrive axes``: list the axes the reachable daemons serve, each with its state.

    arcdrive axes [--json] [--connect ENDPOINT]

One Status query on every axis at once; each axis answers under its own key. Exits 4 when no
axis answers within --timeout-s.
"""
from __future__ import annotations

import argparse
import json
import sys

from arcdrive.protocol.enums import ControlLaw, DriveState, fault_names
from arcdrive.protocol.errors import ArcdriveError
from arcdrive.clients.api.cli_args import EXIT_OK, EXIT_TIMEOUT, add_connection_args, exit_code_of
from arcdrive.clients.api.discover import list_axes
from arcdrive.clients.api.session import ZenohOptions
from arcdrive.clients.commands import command_parser


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = command_parser(subparsers, "axes", "list the axes the reachable daemons serve",
                            __doc__)
    parser.add_argument("--json", action="store_true", help="print one JSON object instead")
    add_connection_args(parser, axis=False)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    options = ZenohOptions.resolve(args.connect, args.zenoh_config, connect_timeout_s=args.timeout_s)
    try:
        axes = list_axes(options, args.timeout_s)
    except ArcdriveError as err:
        return exit_code_of("axes", err)
    for line in axes.unreadable:
        print(f"arcdrive axes: not counted: {line}", file=sys.stderr)
    if args.json:
        print(json.dumps({"axes": {
            axis: {"state": DriveState(s.state).name, "law": ControlLaw(s.law).name,
                   "faults": fault_names(s.faults), "daemon_id": f"{s.daemon_id:016x}"}
            for axis, s in axes.found}, "not_counted": list(axes.unreadable)}))
    for axis, s in axes.found if not args.json else ():
        print(f"axis {axis}: state {DriveState(s.state).name}, law {ControlLaw(s.law).name}, "
              f"faults {fault_names(s.faults)}, daemon {s.daemon_id:016x}")
    if not axes.found:
        where = ", ".join(options.connect) or "the default endpoint"
        print(f"arcdrive axes: no axis answered within {args.timeout_s:g} s at {where}: is "
              "`arcdrive serve` running there?", file=sys.stderr)
        return EXIT_TIMEOUT
    return EXIT_OK
