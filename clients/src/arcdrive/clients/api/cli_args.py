"""The options every remote command shares, and the exit codes they return.

    --axis NAME            axis (default: $ARCDRIVE_AXIS, else "x")
    --connect ENDPOINT     zenoh endpoint of the daemon or a router; repeatable
                           (default: $ARCDRIVE_CONNECT, else tcp/127.0.0.1:7447)
    --zenoh-config FILE    zenoh JSON5 config as the base layer (default: $ARCDRIVE_ZENOH_CONFIG)
    --timeout-s T          wait for the connection, and for each answer (event or reply), s
"""
from __future__ import annotations

import argparse
import math
import os
import sys

from arcdrive.protocol.errors import (
    ArcdriveError, CommandRejected, DriveFault, TrajectoryAborted, TransportTimeout,
)
from arcdrive.clients.api.client import REPLY_TIMEOUT_S, DriveClient
from arcdrive.clients.api.session import ZenohOptions

DRIVE_TIMEOUT_S = 10.0  # an Enable waits this long for the daemon and its drive to answer
EXIT_OK = 0
EXIT_INCOMPLETE = 1  # a waited-for trajectory did not run to its end (superseded, never enabled,
                     # disabled, the daemon stopped), or a recording had gaps (--fail-on-gap)
EXIT_ERROR = 2  # any other arcdrive error (bad option, unreachable daemon): as cli.main
EXIT_REJECTED = 3  # the daemon refused the command or query with a typed Reason
EXIT_TIMEOUT = 4  # no answer in time
EXIT_FAULT = 5  # a fault was raised while waiting
EXIT_TRACKING = 6  # a waited-for trajectory ended, but max |e| exceeded the stated window
EXIT_CODES_HELP = ("exit codes: 0 done (the trajectory ran to its end, enabled); 1 it did not: "
                   "superseded by another command, never enabled, disabled, or the daemon "
                   "stopped (record: gaps, with --fail-on-gap); 2 bad option or daemon unreachable; 3 refused by the daemon; "
                   "4 no answer in time; 5 a fault was raised while waiting; 6 the trajectory "
                   "ended but max |e| exceeded --max-error-um")


def finite_float(text: str) -> float:
    """An option's number: argparse's float, less nan and inf (refused naming the option)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not accepted; a finite number")
    return value


def positive_float(text: str) -> float:
    """A duration, a timeout, a window: a finite number > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not accepted; a number > 0")
    return value


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not accepted; a whole number > 0")
    return value


def add_connection_args(parser: argparse.ArgumentParser, axis: bool = True) -> None:
    """--connect, --zenoh-config, --timeout-s, and (unless ``axis`` is False) --axis."""
    g = parser.add_argument_group("connection")
    if axis:
        g.add_argument("--axis", default=os.environ.get("ARCDRIVE_AXIS", "x"),
                       help="axis name (default: $ARCDRIVE_AXIS or x)")
    g.add_argument("--connect", action="append", default=[], metavar="ENDPOINT",
                   help="zenoh endpoint, e.g. tcp/127.0.0.1:7447; repeatable "
                        "(default: $ARCDRIVE_CONNECT or tcp/127.0.0.1:7447)")
    g.add_argument("--zenoh-config", metavar="FILE", default=None,
                   help="zenoh JSON5 config file (default: $ARCDRIVE_ZENOH_CONFIG)")
    g.add_argument("--timeout-s", type=positive_float, default=REPLY_TIMEOUT_S, metavar="T",
                   help="wait this long to connect and for each answer of the daemon "
                        f"(default {REPLY_TIMEOUT_S:g})")


def client_from_args(args: argparse.Namespace) -> DriveClient:
    options = ZenohOptions.resolve(args.connect, args.zenoh_config,
                                   connect_timeout_s=args.timeout_s)
    return DriveClient(args.axis, options, reply_timeout_s=args.timeout_s)


def exit_code_of(command: str, err: ArcdriveError) -> int:
    """Print the error as ``arcdrive CMD: ...`` and return its exit code."""
    print(f"arcdrive {command}: {err}", file=sys.stderr)
    if isinstance(err, CommandRejected):
        return EXIT_REJECTED
    if isinstance(err, TransportTimeout):
        return EXIT_TIMEOUT
    if isinstance(err, DriveFault):
        return EXIT_FAULT
    if isinstance(err, TrajectoryAborted):
        return EXIT_INCOMPLETE
    return EXIT_ERROR
