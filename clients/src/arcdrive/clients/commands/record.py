"""``arcdrive record``: write telemetry and estimates of a running daemon to CSV files.

    arcdrive record --out run.csv [--duration-s T | --samples N] [--fail-on-gap] [--progress]

Writes ``run.csv`` (one line per control cycle), ``run.estimates.csv`` (one line per θ̂
message) and, at the end, ``run.summary.json``; the telemetry columns are listed below, the
estimates are each θ̂ with its bounds (``M,M_min,M_max,…``). Every sequence gap is reported on stderr as it is found, with
the missing seq range and the missing cycles; the summary (samples, batches, gaps, duration)
goes to stdout. Without --duration-s or --samples it records until Ctrl-C (or SIGTERM). It
exits 4 if no telemetry arrives for --idle-timeout-s, and with --fail-on-gap 1 after a gap.
"""
from __future__ import annotations

import argparse
import json
import signal
import sys

from arcdrive.protocol.errors import ArcdriveError
from arcdrive.runtime.stop_signals import StopSignals
from arcdrive.clients.api.cli_args import (
    EXIT_INCOMPLETE, EXIT_OK, EXIT_TIMEOUT, add_connection_args, client_from_args, exit_code_of,
    positive_float, positive_int,
)
from arcdrive.clients.recording import RecordWriter, summary_path
from arcdrive.clients.recording.session import IDLE_TIMEOUT_S, Recorder, Summary
from arcdrive.clients.commands import command_parser


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = command_parser(subparsers, "record", "record telemetry and estimates to a file",
                            __doc__, epilog=columns_help())
    parser.add_argument("--out", required=True, metavar="FILE", help="telemetry CSV to write")
    until = parser.add_mutually_exclusive_group()
    until.add_argument("--duration-s", type=positive_float, metavar="T", help="record T s of wall time")
    until.add_argument("--samples", type=positive_int, metavar="N", help="record N samples")
    parser.add_argument("--idle-timeout-s", type=positive_float, default=IDLE_TIMEOUT_S, metavar="T",
                        help=f"give up after T s without telemetry (default {IDLE_TIMEOUT_S:g})")
    parser.add_argument("--fail-on-gap", action="store_true", help="exit 1 if any batch was lost")
    parser.add_argument("--progress", action="store_true",
                        help="print a line per batch once it is on disk")
    add_connection_args(parser)
    parser.set_defaults(func=run)


def columns_help() -> str:
    """The telemetry file's columns, each with its unit and meaning, from the field table."""
    from arcdrive.protocol.fields import wire_fields
    from arcdrive.protocol.messages import TelemetrySample

    rows = [("seq", "", "the Telemetry batch the sample came in (+1 per batch)")]
    rows += [(r.name, getattr(r, "unit", ""), r.meaning) for r in wire_fields(TelemetrySample)]
    return "telemetry columns:\n" + "\n".join(
        f"  {name:<8}{unit:<5}{meaning}" for name, unit, meaning in rows)


def summary_lines(s: Summary, writer: RecordWriter) -> list[str]:
    est = (f"{s.estimates} estimates in {writer.estimates_path}" if s.estimates
           else "no estimates")
    runs = s.runs
    spans = ", ".join(f"{a:.4f} .. {b:.4f} s" for a, b in runs)
    lines = [f"recorded {s.samples} samples in {s.batches} batches to {writer.path} ({est})",
             f"loop time {s.loop_duration_s:.4f} s"
             + (f" ({spans})" if len(runs) == 1 else
                f" in {len(runs)} daemon runs ({spans}; the loop time starts again at each "
                "restart: `arcdrive analyze FILE --segment K` analyzes run K)" if runs else "")
             + f", wall time {s.wall_s:.2f} s, ended by {s.ended_by}"]
    if s.stale_rows:
        none = (f", {s.no_position_rows} of them before the drive's first answer (NO_POSITION: "
                "no position at all)" if s.no_position_rows else "")
        lines.append(f"rows without a fresh position: {s.stale_rows} of {s.samples} "
                     f"(FEEDBACK_STALE: a missed or late answer{none}); `arcdrive status`'s "
                     "missed feedback counts the same rows, less the NO_POSITION ones")
    if s.gaps:
        lines.append(f"gaps: {len(s.gaps)} ({s.missing_batches} batches, "
                     f"{sum(s.missing_cycles)} samples missing): "
                     + "; ".join(str(g) for g in s.gaps))
    else:
        lines.append("gaps: 0")
    if s.discontinuities:
        lines.append(f"discontinuities: {len(s.discontinuities)}: "
                     + "; ".join(str(d) for d in s.discontinuities))
    if s.estimate_gaps:
        lines.append(f"estimate gaps: {len(s.estimate_gaps)}: "
                     + "; ".join(str(g) for g in s.estimate_gaps))
    if s.rejected_payloads or s.estimates_skipped:
        lines.append(f"ignored: {s.rejected_payloads} payloads that did not decode, "
                     f"{s.estimates_skipped} estimates with other θ names")
    return lines


def summary_json(s: Summary, writer: RecordWriter) -> dict:
    return {
        "telemetry_file": str(writer.path), "estimates_file": str(writer.estimates_path)
        if s.estimates else None, "samples": s.samples, "batches": s.batches,
        "estimates": s.estimates, "loop_time_first_s": s.t_first_s, "loop_time_last_s": s.t_last_s,
        "loop_duration_s": s.loop_duration_s, "wall_s": s.wall_s, "ended_by": s.ended_by,
        "gaps": [{"first_seq": g.first, "last_seq": g.last, "batches": g.count,
                  "samples": m} for g, m in zip(s.gaps, s.missing_cycles)],
        "estimate_gaps": [{"first_seq": g.first, "last_seq": g.last, "messages": g.count}
                          for g in s.estimate_gaps],
        "discontinuities": [{"expected_seq": d.expected, "got_seq": d.got}
                            for d in s.discontinuities],
        "restarts": [{"row": r.row, "loop_time_before_s": r.t_before_s,
                      "loop_time_after_s": r.t_after_s} for r in s.restarts],
        "theta_units": writer.theta_units, "rejected_payloads": s.rejected_payloads,
        "stale_rows": s.stale_rows, "no_position_rows": s.no_position_rows,
    }


def run(args: argparse.Namespace) -> int:
    if args.samples is not None and args.samples <= 0:
        print("arcdrive record: --samples must be > 0", file=sys.stderr)
        return 2

    def progress(seq: int, total: int) -> None:
        print(f"batch seq {seq} on disk, {total} samples", flush=True)

    try:
        with client_from_args(args) as drive, RecordWriter(args.out) as writer:
            recorder = Recorder(drive, writer, samples=args.samples, duration_s=args.duration_s,
                                idle_timeout_s=args.idle_timeout_s,
                                on_gap=lambda text: print(text, file=sys.stderr, flush=True),
                                on_batch=progress if args.progress else lambda seq, total: None)
            try:
                with StopSignals((signal.SIGTERM,)) as sigterm:
                    sigterm.watch(recorder.stop)
                    summary = recorder.run()
            except KeyboardInterrupt:
                summary = recorder.summary
                summary.ended_by = "interrupt"
            summary_path(writer.path).write_text(json.dumps(summary_json(summary, writer), indent=1))
            print("\n".join(summary_lines(summary, writer)), flush=True)
    except ArcdriveError as err:
        return exit_code_of("record", err)
    if summary.ended_by == "idle":
        print(f"arcdrive record: no telemetry for {args.idle_timeout_s:g} s on axis "
              f"{args.axis!r}; is the daemon running and its loop started?", file=sys.stderr)
        return EXIT_TIMEOUT
    if args.fail_on_gap and (summary.gaps or summary.discontinuities):
        return EXIT_INCOMPLETE
    return EXIT_OK
