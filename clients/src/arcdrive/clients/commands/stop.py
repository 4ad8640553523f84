"""``arcdrive stop``: stop the running trajectory (its own deceleration limit), then hold.

    arcdrive stop [--wait] [--disable] [--emergency]

``--disable`` then ramps the force to zero and disables the drive, also when the stop itself
is refused because a fault is active (the faulted axis is at zero force already);
``--emergency`` sends an EmergencyStop instead (zero force now, raises a fault to clear
afterwards with ``arcdrive control clear-fault``).
"""
from __future__ import annotations

import argparse
import sys

from arcdrive.protocol.enums import fault_names
from arcdrive.protocol.errors import ArcdriveError, CommandRejected, DriveFault
from arcdrive.clients.api.cli_args import EXIT_OK, add_connection_args, client_from_args, exit_code_of
from arcdrive.clients.commands import command_parser


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = command_parser(subparsers, "stop", "stop the motion on a running daemon", __doc__)
    parser.add_argument("--wait", action="store_true", help="wait until the axis holds")
    parser.add_argument("--disable", action="store_true", help="then disable the drive")
    parser.add_argument("--emergency", action="store_true",
                        help="EmergencyStop: zero force at once (a fault to clear afterwards)")
    add_connection_args(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        with client_from_args(args) as drive:
            if args.emergency:
                drive.emergency_stop()
                print("emergency stop: accepted")
                return EXIT_OK
            faulted = False
            try:
                result = drive.stop(wait=args.wait)
            except (CommandRejected, DriveFault) as err:
                if not args.disable:
                    raise
                # a faulted axis is already at zero force; disabling must always be possible
                refused_faulted = isinstance(err, CommandRejected) and err.reason == "FAULT_ACTIVE"
                faulted = refused_faulted or isinstance(err, DriveFault)
                said = ("refused (FAULT_ACTIVE): a faulted axis is already at zero force"
                        if refused_faulted else str(err))
                print(f"arcdrive stop: {said}; disabling all the same", file=sys.stderr)
            else:
                print(f"stop: accepted (seq {result.seq})")
                if result.report is not None:
                    r = result.report
                    print(f"holding at y_d = {r.final_y_d_m:+.6f} m, y = {r.final_y_m:+.6f} m")
            if args.disable:
                drive.disable()
                still = fault_names(drive.status().faults) if faulted else "none"
                print("disable: accepted" + (f"; still active: {still}, until: arcdrive control "
                                             "clear-fault" if still != "none" else ""))
    except ArcdriveError as err:
        return exit_code_of("stop", err)
    return EXIT_OK
