"""``arcdrive analyze``: fit a model to measured data, trace and add what it lacks.

    arcdrive analyze DATA --columns time=COL,position=COL,input=COL[,reference=COL]
                     [--model MODEL.toml | --model emps] [--json] [--report DIR]
                     [--twin-out TWIN.toml]

``--twin-out`` writes a twin of the measured axis (the final fit and every effect found, in the
unit of the input column, each value with its source) and TWIN.base.toml, the rigid base fit
beside it; ``arcdrive replay TWIN.toml DATA …`` checks both against the recording.
``--json`` (and DIR/analysis.json) include ``law_extensions``: what ``arcdrive augment`` sends.

The file and the arguments are checked before the analysis starts, so a wrong one is refused
at once. The first line says how much of the record the analysis used, and why not all (rows
without a fresh position, rest, skipped cycles). A recording whose loop time goes back (the
daemon restarted while ``arcdrive record`` ran) holds several runs: ``--segment K`` analyzes
run K. On a terminal, the stages are shown as they run.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from arcdrive.protocol.errors import AnalysisError, ConfigError
from arcdrive.clients.commands import command_parser
from arcdrive.clients.recording import datafile
from arcdrive.clients.stages import Stages

STAGES = ("importing the analysis (numpy, scipy)", "loading the data", "fitting and tracing",
          "writing the report")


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
    p.add_argument("--segment", type=_run_number, metavar="K", default=None,
                   help="analyze run K (1, 2, ...) of a recording that holds several: its loop "
                        "time goes back where the daemon restarted")
    p.add_argument("--twin-out", metavar="TWIN.toml", default=None,
                   help="write a twin config of the measured axis (and TWIN.base.toml, the base fit) "
                        "for `arcdrive twin --config` and `arcdrive replay`")
    p.set_defaults(func=run)


def _run_number(text: str) -> int:
    """--segment's K (the cli_args types would import the zenoh client: not for a file check)."""
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not accepted; a run number 1, 2, ...")
    return int(text)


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


def pick_run(data: datafile.DataFile, segment: int | None) -> datafile.Run | None:
    """The run to analyze: the only one, or --segment K's; AnalysisError otherwise."""
    if segment is not None and segment > max(len(data.runs), 1):
        raise AnalysisError(f"--segment {segment}: {data.path} holds {len(data.runs)} run(s); "
                            f"accepted: 1..{len(data.runs)}")
    if len(data.runs) > 1 and segment is None:
        raise AnalysisError(datafile.runs_text(data))
    return data.runs[(segment or 1) - 1] if data.runs else None


def usage_line(result, run: datafile.Run | None) -> str:
    """How much of the record the analysis used, and why not more."""
    prep = result.prep
    fs, q = prep.fs_hz, prep.decimation
    used_s = prep.kept.size * q / fs
    span_s = (run.t_last_s - run.t_first_s) if run is not None else prep.t_full[-1] - prep.t_full[0]
    share = used_s / span_s if span_s > 0 else 1.0
    t0, t1 = prep.t_full[prep.kept[0]], prep.t_full[prep.kept[-1]]
    why = []
    if run is not None and run.stale:
        none = f", {run.no_position} of them before the drive's first answer" if run.no_position else ""
        why.append(f"{run.stale} of {run.rows} rows without a fresh position (FEEDBACK_STALE{none})")
    if prep.rest_s > 0:
        why.append(f"{prep.rest_s:.3g} s at rest")
    if prep.filled:
        why.append(f"{prep.filled} skipped or stale cycles filled, and kept away from")
    reason = "; left out: " + ", ".join(why) if why else ""
    return (f"used {share:.0%} of the record: {prep.kept.size} samples (every {q}th) over "
            f"{used_s:.3g} s of its {span_s:.3g} s, t = {t0:.3f}..{t1:.3f} s{reason}")


def run(args: argparse.Namespace) -> int:
    if args.report:
        check_report_dir(args.report)
    names = datafile.column_names(args.columns)
    if args.twin_out:
        check_twin_out(args.twin_out)
    data = datafile.inspect(args.data, names)
    chosen = pick_run(data, args.segment)
    with Stages(STAGES) as stages:
        stages.begin(STAGES[0])
        from arcdrive.clients.ident import analyze, load, load_model, parse_columns
        from arcdrive.clients.ident.text import format_report

        columns = parse_columns(args.columns)
        model = load_model(args.model)
        stages.begin(STAGES[1])
        recording = _load(load, data, chosen, columns)
        stages.begin(STAGES[2])
        result = analyze(recording, model)
        stages.begin(STAGES[3])
        usage = usage_line(result, chosen)
        if args.twin_out:
            from arcdrive.clients.ident.twinout import write_twin

            try:
                twin, base = write_twin(result, args.data, args.twin_out, columns["input"].scale)
            except OSError as err:
                raise ConfigError(f"--twin-out {args.twin_out}: cannot write it ({err.strerror or err})") from err
        from arcdrive.clients.ident.document import finite
        doc = finite(result.to_dict() | {"usage": usage, "segment": args.segment})
        paths = _write_report(result, args.report, doc) if args.report else []
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(usage)
    if args.twin_out:
        print(f"twin: {twin} (rigid base model: {base})")
    print(format_report(result), end="")
    if paths:
        print(f"report: {', '.join(str(p) for p in paths)}")
    return 0


def _load(load, data: datafile.DataFile, chosen: datafile.Run | None, columns):
    """The recording, or only its run ``chosen`` when the file holds several."""
    if chosen is None or len(data.runs) == 1:
        return load(data.path, columns)
    import tempfile

    with tempfile.TemporaryDirectory(prefix="arcdrive-analyze-") as tmp:
        part = Path(tmp) / f"{data.path.stem}.segment.csv"
        datafile.write_run(data, chosen, part)
        return load(part, columns)


def _write_report(result, directory: str, doc: dict) -> list[Path]:
    from arcdrive.clients.ident.report import write_report

    try:
        paths = write_report(result, directory)
        out = Path(directory) / "analysis.json"
        out.write_text(json.dumps(doc, indent=2))
    except OSError as err:
        raise ConfigError(f"--report {directory}: cannot write the report "
                          f"({err.strerror or err})") from err
    return [*paths, out]
