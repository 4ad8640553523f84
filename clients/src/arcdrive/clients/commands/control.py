"""``arcdrive control``: the controller commands of a running daemon.

    arcdrive control enable [--wait] | disable | clear-fault | reset-estimates | emergency-stop
    arcdrive control law DCARC1|DCARC2|PID

Each waits for the daemon's answer; a refusal prints the typed reason and exits 3. Enable is
sent once a drive answers on the axis (a daemon and drive just started are waited for, up to
--drive-timeout-s; then exit 4, naming what was missing). An accepted Enable is a request:
the drive walks to OPERATION_ENABLED in a few cycles, or faults (no drive answers:
FEEDBACK_WATCHDOG). ``enable --wait`` waits for the state and exits 0 once the axis is
OPERATION_ENABLED, 5 on a fault, 4 if it is neither within --timeout-s, naming the state.
"""
from __future__ import annotations

import argparse
import time

from arcdrive.protocol.enums import ControlLaw, DriveState, fault_names
from arcdrive.protocol.errors import ArcdriveError, DriveFault, TransportTimeout
from arcdrive.clients.api.cli_args import (
    DRIVE_TIMEOUT_S, EXIT_OK, add_connection_args, client_from_args, exit_code_of,
    positive_float)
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
    parser.add_argument("--wait", action="store_true",
                        help="with 'enable': wait until the axis is OPERATION_ENABLED")
    parser.add_argument("--drive-timeout-s", type=positive_float, default=DRIVE_TIMEOUT_S,
                        metavar="T", help="with 'enable': how long to wait for the daemon and "
                                          f"its drive to answer (default {DRIVE_TIMEOUT_S:g} s)")
    add_connection_args(parser)
    parser.set_defaults(func=run)


POLL_S = 0.05


def wait_enabled(drive, timeout_s: float) -> DriveState:
    """Status until OPERATION_ENABLED; DriveFault on a fault, TransportTimeout naming the state."""
    deadline = time.monotonic() + timeout_s
    while True:
        status = drive.status()
        if status.faults:
            raise DriveFault(f"the axis faulted instead of enabling: {fault_names(status.faults)}; "
                             "see `arcdrive status`, then clear the fault")
        if status.state == DriveState.OPERATION_ENABLED:
            return DriveState.OPERATION_ENABLED
        if time.monotonic() >= deadline:
            raise TransportTimeout(f"the axis is {DriveState(status.state).name}, not "
                                   f"OPERATION_ENABLED, {timeout_s:g} s after the Enable")
        time.sleep(POLL_S)


def run(args: argparse.Namespace) -> int:
    if (args.action == "law") != (args.law is not None):
        print("arcdrive control: 'law' takes one of DCARC1, DCARC2, PID; the other actions take none")
        return 2
    if args.wait and args.action != "enable":
        print(f"arcdrive control: --wait is for 'enable' only, not {args.action!r}")
        return 2
    try:
        with client_from_args(args) as drive:
            if args.action == "law":
                drive.select_law(args.law)
            elif args.action == "enable":
                drive.wait_drive(args.drive_timeout_s)
                drive.enable()
            else:
                getattr(drive, ACTIONS[args.action])()
            print(f"{args.action}{' ' + args.law if args.law else ''}: accepted", flush=True)
            if args.wait:
                wait_enabled(drive, args.timeout_s)
                print("the axis is OPERATION_ENABLED")
    except ArcdriveError as err:
        return exit_code_of("control", err)
    return EXIT_OK
