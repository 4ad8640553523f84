"""``arcdrive control``: the controller commands of a running daemon.

    arcdrive control enable | disable | clear-fault | reset-estimates | emergency-stop
    arcdrive control law DCARC1|DCARC2|PID

Each waits for the daemon's answer; a refusal prints the typed reason and exits 3.
"""
from __future__ import annotations

import argparse

from arcdrive.protocol.enums import ControlLaw
from arcdrive.protocol.errors import ArcdriveError
from arcdrive.clients.api.cli_args import EXIT_OK, add_connection_args, client_from_args, exit_code_of
from arcdrive.clients.commands import command_parser

ACTIONS = {
    "enable": "enable",
    "disable": "disable",
    "clear-fault": "clear_fault",
    "reset-estimates": "reset_estimates",
    "emergency-stop": "emergency_stop",
}


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = command_parser(subparsers, "control", "enable, disable, clear a fault, select the law, ...",
                            __doc__)
    parser.add_argument("action", choices=[*ACTIONS, "law"], help="what to do")
    parser.add_argument("law", nargs="?", choices=[law.name for law in ControlLaw],
                        help="with 'law': the control law to select")
    add_connection_args(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if (args.action == "law") != (args.law is not None):
        print("arcdrive control: 'law' takes one of DCARC1, DCARC2, PID; the other actions take none")
        return 2
    try:
        with client_from_args(args) as drive:
            if args.action == "law":
                drive.select_law(args.law)
            else:
                getattr(drive, ACTIONS[args.action])()
    except ArcdriveError as err:
        return exit_code_of("control", err)
    print(f"{args.action}{' ' + args.law if args.law else ''}: accepted")
    return EXIT_OK
