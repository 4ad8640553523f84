"""``arcdrive move sine|p2p``: command a trajectory on a running daemon and report it.

    arcdrive move sine [--amplitude-m 0.05 --omega-rad-s 4 --offset-m 0 --duration-s 10]
    arcdrive move p2p --to X --vmax V --amax A [--dwell-s D]

Waits for the daemon's COMMAND_ACCEPTED / COMMAND_REJECTED event; with ``--wait`` also for the
trajectory to end, then prints the final position and error.
"""
from __future__ import annotations

import argparse

from arcdrive.protocol.errors import ArcdriveError
from arcdrive.protocol.messages import Move, Sinusoid
from arcdrive.clients.api.cli_args import (
    DRIVE_TIMEOUT_S, EXIT_CODES_HELP, EXIT_INCOMPLETE, EXIT_OK, EXIT_TRACKING,
    add_connection_args, client_from_args, exit_code_of, finite_float, positive_float,
)
from arcdrive.clients.api.client import MoveResult
from arcdrive.clients.commands import command_parser

MAX_ERROR_UM = 100.0   # move --wait: a run whose max |e| exceeds this lost tracking


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = command_parser(subparsers, "move", "command a trajectory on a running daemon",
                            __doc__, epilog=EXIT_CODES_HELP)
    kinds = parser.add_subparsers(dest="kind", metavar="KIND", required=True)
    sine = kinds.add_parser("sine", help="y_d = offset + A sin(ω t) for a duration, then hold",
                            epilog=EXIT_CODES_HELP)
    sine.add_argument("--amplitude-m", type=finite_float, default=0.05, help="A, m (default 0.05)")
    sine.add_argument("--omega-rad-s", type=finite_float, default=4.0, help="ω, rad/s (default 4)")
    sine.add_argument("--offset-m", type=finite_float, default=0.0, help="offset, m (default 0)")
    sine.add_argument("--duration-s", type=finite_float, default=10.0, help="duration, s (default 10)")
    p2p = kinds.add_parser("p2p", help="rest-to-rest move within v_max and a_max", epilog=EXIT_CODES_HELP)
    p2p.add_argument("--to", type=finite_float, required=True, metavar="X", help="target, m")
    p2p.add_argument("--vmax", type=finite_float, required=True, metavar="V", help="v_max, m/s")
    p2p.add_argument("--amax", type=finite_float, required=True, metavar="A", help="a_max, m/s²")
    p2p.add_argument("--dwell-s", type=finite_float, default=0.0, metavar="D",
                     help="rest at the target afterwards, s (default 0)")
    for p in (sine, p2p):
        p.add_argument("--enable", action="store_true",
                       help="send Enable first, once a drive answers on the axis (waited for "
                            "up to --drive-timeout-s)")
        p.add_argument("--drive-timeout-s", type=positive_float, default=DRIVE_TIMEOUT_S,
                       metavar="T", help="with --enable: how long to wait for the daemon and "
                                         f"its drive to answer (default {DRIVE_TIMEOUT_S:g} s)")
        p.add_argument("--wait", action="store_true", help="wait for the trajectory to end")
        p.add_argument("--wait-timeout-s", type=positive_float, default=None, metavar="T",
                       help="give up waiting after T s of wall time (default: 2 × nominal "
                            "duration + 5 s of the loop's own time)")
        p.add_argument("--max-error-um", type=positive_float, default=MAX_ERROR_UM, metavar="E",
                       help=f"with --wait: exit {EXIT_TRACKING} when max |e| over the trajectory "
                            f"exceeds E µm (default {MAX_ERROR_UM:g}; the daemon itself faults "
                            "beyond safety.tracking_error_max_m, 1 mm by default)")
        add_connection_args(p)
        p.set_defaults(func=run)


def trajectory_of(args: argparse.Namespace) -> Sinusoid | Move:
    if args.kind == "sine":
        return Sinusoid(args.amplitude_m, args.omega_rad_s, args.offset_m, args.duration_s)
    return Move(args.to, args.vmax, args.amax, args.dwell_s)


def describe(t: Sinusoid | Move) -> str:
    if isinstance(t, Sinusoid):
        return (f"sine {t.offset_m:+.6f} m + {t.amplitude_m:.6f} m · sin({t.omega_rad_s:g} rad/s · t)"
                f" for {t.duration_s:g} s")
    return (f"p2p to {t.target_m:+.6f} m (v_max {t.v_max_m_s:g} m/s, a_max {t.a_max_m_s2:g} m/s², "
            f"dwell {t.dwell_s:g} s)")


def report_lines(result: MoveResult) -> list[str]:
    r = result.report
    if r is None:
        return []
    how = "completed" if r.completed else "superseded by another trajectory"
    lines = [f"{how} after {r.duration_s:.4f} s of loop time ({r.samples} samples): "
             f"y = {r.final_y_m:+.6f} m, y_d = {r.final_y_d_m:+.6f} m, "
             f"e = {r.final_e_m * 1e6:+.3f} µm, max |e| = {r.max_abs_e_m * 1e6:.3f} µm"]
    if r.telemetry_pauses:
        lines.append(f"telemetry paused {r.telemetry_pauses} time(s) (the daemon answered its "
                     "status meanwhile): max |e| is over the samples that came")
    return lines


def run(args: argparse.Namespace) -> int:
    try:
        trajectory = trajectory_of(args)
        with client_from_args(args) as drive:
            if args.enable:
                drive.wait_drive(args.drive_timeout_s)
                drive.enable()
            result = drive.move(trajectory, wait=args.wait, wait_timeout_s=args.wait_timeout_s)
    except ArcdriveError as err:
        return exit_code_of("move", err)
    print(f"{describe(trajectory)}: accepted (seq {result.seq})")
    for line in report_lines(result):
        print(line)
    if result.report is not None and not result.report.completed:
        return EXIT_INCOMPLETE
    if result.report is not None and result.report.max_abs_e_m * 1e6 > args.max_error_um:
        print(f"tracking lost: max |e| = {result.report.max_abs_e_m * 1e6:.1f} µm exceeds "
              f"--max-error-um {args.max_error_um:g} µm", flush=True)
        return EXIT_TRACKING
    return EXIT_OK
