"""``arcdrive monitor``: stream a running daemon's telemetry and θ̂ to rerun.

    arcdrive monitor [--spawn | --connect-viewer URL | --save FILE.rrd | --web PORT]
                     [--duration-s T | --samples N] [--pitch-m 0.06]

Logs e, u, y/y_d, every θ̂_i with its bounds, and the ripple estimate Â_rᵀS_r(x) against
position, with a blueprint that lays them out (entity paths /tracking/e in µm, /input/u in
V, /position/y in mm, /ripple/…, /theta/<name>, /theta_box/<name>, /events).
``--spawn`` (the default) opens a viewer window on 127.0.0.1:9876 (or streams to the one already
there), ``--connect-viewer`` streams to a running one (e.g. rerun+http://127.0.0.1:9876/proxy),
``--save`` writes an .rrd. ``--web PORT`` serves
rerun's web viewer at http://127.0.0.1:PORT with the blueprint applied, for an operator who
watches in a browser (through an SSH tunnel from another machine: the viewer's server has no
access control, so every viewer the monitor starts binds loopback only); the page and its
data end with the monitor. ``arcdrive monitor-snapshot --web PORT --out FILE.png`` saves what
a browser shows there. Note that ``--connect`` is the zenoh endpoint of the daemon, as in
every remote command.

Every sample that arrives is taken. While the monitor keeps up it logs each one (``--bin-ms``
asks for coarser: each series as the min and max of every B ms); when a batch waited more than
0.25 s it logs min/max bins, wider step by step, and finer again once it has caught up, so the
log stays within about a second of the loop and holds every part of the run with its peaks.
What arrived before the end is logged before it exits. The summary line counts the samples
taken, the loop time they span, the samples not logged as points (and the widest bin), the
gaps and the longest wait.
"""
from __future__ import annotations

import argparse
import contextlib
import signal
import sys

import rerun as rr

from arcdrive.protocol.errors import ArcdriveError
from arcdrive.runtime.stop_signals import StopSignals
from arcdrive.clients.api.cli_args import (
    EXIT_OK, EXIT_TIMEOUT, add_connection_args, client_from_args, exit_code_of, positive_float,
    positive_int,
)
from arcdrive.clients.monitor.ripple import PITCH_M
from arcdrive.clients.monitor.session import BINS_S, IDLE_TIMEOUT_S, Monitor
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.clients.monitor.stream import LiveBlueprint, open_stream
from arcdrive.clients.monitor.viewer import (
    VIEWER_PORT, spawn_viewer, viewer_grpc_url, web_viewer, web_viewer_url,
)
from arcdrive.clients.commands import command_parser

# a browser's viewer draws every point in one thread (and, headless, in software): a live
# page that ingests 2.5 kHz falls behind the stream; 200 points a second per series keep up
WEB_BIN_S = 0.01
WEB_CLOSING = ("the web viewer closes now: a page still open on it loses its data source "
               "(\"Data source failed … Failed to fetch\")")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = command_parser(subparsers, "monitor", "stream telemetry and estimates to rerun",
                            __doc__)
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--spawn", action="store_true", help="spawn a local viewer (default)")
    where.add_argument("--connect-viewer", metavar="URL", help="stream to a running viewer")
    where.add_argument("--save", metavar="FILE", help="write an .rrd file instead")
    where.add_argument("--web", type=int, metavar="PORT",
                       help="serve the web viewer at http://127.0.0.1:PORT (data on PORT+1)")
    until = parser.add_mutually_exclusive_group()
    until.add_argument("--duration-s", type=positive_float, metavar="T", help="stop after T s of wall time")
    until.add_argument("--samples", type=positive_int, metavar="N", help="stop after N samples")
    parser.add_argument("--idle-timeout-s", type=positive_float, default=IDLE_TIMEOUT_S, metavar="T",
                        help=f"stop after T s without telemetry (default {IDLE_TIMEOUT_S:g})")
    parser.add_argument("--bin-ms", type=float, default=None, metavar="B",
                        choices=[b * 1e3 for b in BINS_S],
                        help="log each series as the min and max of every B ms of loop time "
                             f"(one of {', '.join(f'{b * 1e3:g}' for b in BINS_S)}; default: "
                             f"{WEB_BIN_S * 1e3:g} with --web, else 0, every sample while the "
                             "monitor keeps up; it logs coarser bins when it falls behind)")
    parser.add_argument("--pitch-m", type=positive_float, default=PITCH_M,
                        help=f"magnet pitch P of S_r(x), m (default {PITCH_M:g})")
    add_connection_args(parser)
    parser.set_defaults(func=run)


def _open(args: argparse.Namespace) -> rr.RecordingStream:
    if args.save:
        return open_stream(save=args.save)
    if args.web is not None:
        return open_stream(connect=web_viewer_url(args.web)[1])
    if args.connect_viewer:
        return open_stream(connect=args.connect_viewer)
    spawn_viewer()
    return open_stream(connect=viewer_grpc_url(VIEWER_PORT))


def run(args: argparse.Namespace) -> int:
    if args.web is not None and not 1024 <= args.web <= 65534:
        print(f"arcdrive monitor: --web {args.web}; accepted: a port in 1024..65534 "
              "(the data port is PORT+1)", file=sys.stderr)
        return 2
    try:
        with contextlib.ExitStack() as stack:
            if args.web is not None:
                stack.enter_context(web_viewer(args.web))
            return _monitor(args)
    except ArcdriveError as err:
        return exit_code_of("monitor", err)


def _monitor(args: argparse.Namespace) -> int:
    try:
        with client_from_args(args) as drive:
            rec = _open(args)
            try:
                sink = RerunSink(rec, pitch_m=args.pitch_m, on_theta=LiveBlueprint(rec).for_run())
                bin_ms = args.bin_ms if args.bin_ms is not None else (
                    WEB_BIN_S * 1e3 if args.web is not None else 0.0)
                monitor = Monitor(drive, sink, samples=args.samples, duration_s=args.duration_s,
                                  idle_timeout_s=args.idle_timeout_s,
                                  bin_min_s=next(b for b in BINS_S if abs(b * 1e3 - bin_ms) < 1e-9),
                                  on_text=lambda text: print(text, file=sys.stderr, flush=True))
                try:
                    with StopSignals((signal.SIGTERM,)) as sigterm:
                        sigterm.watch(monitor.stop)
                        ended = monitor.run()
                except KeyboardInterrupt:
                    ended = "interrupt"
                finally:
                    sink.close()
            finally:
                rec.flush()
                rec.disconnect()
    except ArcdriveError as err:
        return exit_code_of("monitor", err)
    monitor.ended_by = ended
    print(monitor.summary() + (f"; saved {args.save}" if args.save else "")
          + (f"; {WEB_CLOSING}" if args.web is not None else ""), flush=True)
    return EXIT_TIMEOUT if ended == "idle" and sink.samples_taken == 0 else EXIT_OK
