"""``arcdrive analyze``: fit a model to measured data, trace and add what it lacks.

    arcdrive analyze DATA --columns time=COL,position=COL,input=COL[,reference=COL]
                     [--model MODEL.toml | --model emps] [--json] [--report DIR]
                     [--twin-out TWIN.toml]

``--twin-out`` writes a twin of the measured axis (the final fit and every effect found, in the
unit of the input column, each value with its source) and TWIN.base.toml, the rigid base fit
beside it; ``arcdrive replay TWIN.toml DATA …`` checks both against the recording.
``--json`` (and DIR/analysis.json) include ``law_extensions``: what ``arcdrive augment`` sends.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from arcdrive.protocol.errors import ConfigError
from arcdrive.clients.commands import command_parser


def register(subparsers: argparse._SubParsersAction) -> None:
    p = command_parser(subparsers, "analyze", "fit a model to measured data, trace and add what it lacks",
                       __doc__)
    p.add_argument("data", metavar="DATA", help="a recording or any CSV file with a header line")
    p.add_argument("--columns", required=True,
                   help="ROLE=COLUMN[*SCALE] for time, position, input (and reference), e.g. "
                        "time=t_s,position=pos_um*1e-6,input=u_V")
    p.add_argument("--model", default=None,
                   help="a model TOML file, or a bundled model name (dcarc, emps, emps_zoh); default: the paper's eq. (7)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--report", metavar="DIR", default=None,
                   help="write PNG plots, a Markdown summary and analysis.json (the --json "
                        "document, what `arcdrive augment` reads) to DIR")
    p.add_argument("--twin-out", metavar="TWIN.toml", default=None,
                   help="write a twin config of the measured axis (and TWIN.base.toml, the base fit) "
                        "for `arcdrive twin --config` and `arcdrive replay`")
    p.set_defaults(func=run)


def _finite(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_finite(v) for v in x]
    return x


def check_report_dir(directory: str) -> Path:
    """Before any work: --report must name a folder that exists or can be made (it is made
    now, so a place the analysis could not write to is refused before the analysis runs)."""
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--report {directory}: is a file; accepted: a folder, new or existing")
    parent = next((p for p in out.absolute().parents if p.exists()), None)
    if parent is not None and not parent.is_dir():
        raise ConfigError(f"--report {directory}: cannot be made under {parent}, a file; accepted: "
                          "a folder in a writable place")
    try:
        out.mkdir(parents=True, exist_ok=True)
        _writable(out)
    except OSError as err:
        raise ConfigError(f"--report {directory}: cannot write there ({err.strerror or err}); "
                          "accepted: a folder in a writable place") from err
    return out


def check_twin_out(path: str) -> None:
    """Before any work: --twin-out must name a file in a folder that exists and takes files."""
    p = Path(path)
    accepted = "accepted: a file name in an existing folder, e.g. twin.toml"
    if p.is_dir():
        raise ConfigError(f"--twin-out {path}: is a folder; {accepted}")
    folder = p.absolute().parent
    if not folder.is_dir():
        what = "is a file" if folder.exists() else "does not exist"
        raise ConfigError(f"--twin-out {path}: the folder {folder} {what}; {accepted}")
    try:
        _writable(p.absolute().parent)
    except OSError as err:
        raise ConfigError(f"--twin-out {path}: cannot write there ({err.strerror or err}); {accepted}") from err


def _writable(folder: Path) -> None:
    """OSError unless a file can be made in ``folder`` (tried, not inferred from its mode)."""
    import tempfile
    with tempfile.TemporaryFile(dir=folder):
        pass


def run(args: argparse.Namespace) -> int:
    from arcdrive.clients.ident import analyze, load, load_model, parse_columns
    from arcdrive.clients.ident.text import format_report

    if args.report:
        check_report_dir(args.report)
    columns = parse_columns(args.columns)
    if args.twin_out:
        check_twin_out(args.twin_out)
    result = analyze(load(args.data, columns), load_model(args.model))
    if args.twin_out:
        from arcdrive.clients.ident.twinout import write_twin

        try:
            twin, base = write_twin(result, args.data, args.twin_out, columns["input"].scale)
        except OSError as err:
            raise ConfigError(f"--twin-out {args.twin_out}: cannot write it ({err.strerror or err})") from err
        if not args.json:
            print(f"twin: {twin} (rigid base model: {base})")
    if args.json:
        print(json.dumps(_finite(result.to_dict()), indent=2))
    else:
        print(format_report(result), end="")
    if args.report:
        from arcdrive.clients.ident.report import write_report

        try:
            paths = write_report(result, args.report)
            doc = Path(args.report) / "analysis.json"
            doc.write_text(json.dumps(_finite(result.to_dict()), indent=2))
        except OSError as err:
            raise ConfigError(f"--report {args.report}: cannot write the report "
                              f"({err.strerror or err})") from err
        paths.append(doc)
        if not args.json:
            print(f"report: {', '.join(str(p) for p in paths)}")
    return 0
