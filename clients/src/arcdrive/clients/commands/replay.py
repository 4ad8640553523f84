"""``arcdrive replay``: how well a twin predicts a recording, under the controller that made it.

    arcdrive replay TWIN.toml RECORDING --columns time=COL,position=COL,input=COL,reference=COL[,added_input=COL]
                    --controller emps|daemon:CONFIG.toml[#AXIS] [--baseline BASE.toml] [--json] [--report DIR]

The twin is driven by the recording's reference under the controller (``emps``: the EMPS rig's
loop; ``daemon:CONFIG.toml``: arcdrive's law with that daemon's gains and law extensions), and
its position and input are compared with the measured ones as the EMPS benchmark does
(relative errors, fractions in --json), beside a rigid baseline run in the same invocation:
BASE.toml, by default TWIN.base.toml when ``analyze --twin-out`` wrote one, else the twin
without its effects. ``input`` is in the twin's unit (the controller's output, V);
``added_input`` is what was added to the command before the plant (the EMPS pulses).
``--report DIR`` writes replay.json and the overlay plots.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from arcdrive.protocol.errors import ConfigError
from arcdrive.clients.commands import command_parser


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(subparsers, "replay", "replay a twin under the axis's controller on a recording",
                       __doc__)
    p.add_argument("twin", metavar="TWIN.toml", help="a twin config (e.g. from analyze --twin-out)")
    p.add_argument("data", metavar="RECORDING", help="a recording or any CSV file with a header line")
    p.add_argument("--columns", required=True,
                   help="ROLE=COLUMN[*SCALE] for time, position, input, reference (and added_input)")
    p.add_argument("--controller", required=True, metavar="emps|daemon:CONFIG.toml",
                   help="the controller that made the recording")
    p.add_argument("--baseline", metavar="BASE.toml", default=None,
                   help="the rigid model to compare with (default: TWIN.base.toml if it exists, "
                        "else the twin without its effects)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.add_argument("--report", metavar="DIR", default=None, help="write replay.json and overlay plots (PNG) to DIR")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from arcdrive.clients.commands.analyze import check_report_dir
    from arcdrive.clients.ident.document import finite
    from arcdrive.clients.compose.replay import controller_factory, replay
    from arcdrive.clients.ident import load, parse_columns
    from arcdrive.clients.ident.twinout import base_path
    from arcdrive.twin.config import load_twin_config

    if args.report:
        check_report_dir(args.report)
    params, effects = load_twin_config(args.twin)
    base_file = args.baseline or (str(base_path(args.twin)) if base_path(args.twin).exists() else None)
    baseline = load_twin_config(base_file) if base_file else None
    rec = load(args.data, parse_columns(args.columns))
    result = replay(params, effects, rec, controller_factory(args.controller, 1.0 / rec.sample_rate_hz), baseline)
    doc = finite(result.to_dict()) | {"twin": args.twin, "baseline": base_file or "the twin without its effects",
                                       "recording": args.data}
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(_text(doc), end="")
    if args.report:
        from arcdrive.clients.compose.replay.plots import write_plots

        out = Path(args.report)
        try:
            out.mkdir(parents=True, exist_ok=True)
            (out / "replay.json").write_text(json.dumps(doc, indent=2))
            paths = write_plots(result, out)
        except OSError as err:
            raise ConfigError(f"--report {args.report}: cannot write the report ({err.strerror or err})") from err
        if not args.json:
            print(f"report: {', '.join(str(p) for p in [out / 'replay.json', *paths])}")
    return 0


def _text(doc: dict) -> str:
    rigid = doc["rigid"]
    lines = [f"replay of {doc['recording']} ({doc['samples']} samples, {doc['duration_s']:.4g} s) under {doc['controller']}",
             f"twin: {doc['twin']}; baseline: {doc['baseline']}",
             f"{'':28}{'twin':>12}{'baseline':>12}",
             f"{'position relative error':28}{doc['position_relative_error']:12.4%}{rigid['position_relative_error']:12.4%}",
             f"{'input relative error':28}{doc['input_relative_error']:12.4%}{rigid['input_relative_error']:12.4%}"]
    if doc.get("tracking_error_correlation") is not None:
        lines += [f"{'tracking error correlation':28}{doc['tracking_error_correlation']:12.4f}"
                  f"{rigid['tracking_error_correlation']:12.4f}",
                  f"{'L2[e] replayed (µm)':28}{doc['L2e_replayed_um']:12.4g}{rigid['L2e_replayed_um']:12.4g}",
                  f"{'L2[e] recorded (µm)':28}{doc['L2e_recorded_um']:12.4g}"]
    return "\n".join(lines) + "\n"
