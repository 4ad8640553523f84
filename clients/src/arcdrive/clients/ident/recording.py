"""A recording to analyse, and the CSV loader that makes one.

A recording is four aligned signals: time, measured position, the input that drove the
plant, and optionally the position reference; a replay (``arcdrive replay``) may also take an
``added_input``: what was added to the controller's command before the plant (the EMPS run's
force pulses), in the input's unit. Names and units in the file are the user's;
``parse_columns`` maps them (``time=COL,position=COL,input=COL[,reference=COL]``), each with
an optional scale factor to SI (``position=pos_um*1e-6``, ``time=t_ms*0.001``).

Loaders are small functions ``(path, mapping) -> Recording`` registered in ``LOADERS`` by file
suffix, so another format (the ``arcdrive record`` file) can be added beside CSV.
"""
from __future__ import annotations

import csv
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from arcdrive.protocol.enums import SampleFlags

from arcdrive.protocol.errors import AnalysisError, ConfigError

ROLES = ("time", "position", "input", "reference", "added_input")
REQUIRED = ("time", "position", "input")
MAX_JITTER = 0.05  # largest accepted |dt - median dt| / median dt
MAX_FILL_PERIODS = 1000  # a gap of skipped cycles longer than this is not filled
ARROW_STREAM_START = b"\xff\xff\xff\xff"  # an Arrow IPC stream opens with this continuation marker


@dataclass(frozen=True, slots=True)
class Column:
    """One role's source: a column name and the factor that brings it to SI units."""

    name: str
    scale: float = 1.0


@dataclass(frozen=True, slots=True)
class Recording:
    """Aligned, uniformly sampled signals. ``input`` is in the model's input unit (V or N)."""

    time_s: np.ndarray
    position_m: np.ndarray
    input: np.ndarray
    reference_m: np.ndarray | None = None
    source: str = ""
    filled: np.ndarray | None = None  # bool per sample: a skipped cycle, filled (see from_arrays)
    added_input: np.ndarray | None = None  # added to the controller's command (replay only)

    @property
    def sample_rate_hz(self) -> float:
        return float(1.0 / np.median(np.diff(self.time_s)))

    def __len__(self) -> int:
        return int(self.time_s.size)


def parse_columns(text: str) -> dict[str, Column]:
    """``"time=t,position=x*1e-3,input=u"`` -> {role: Column}. Raises ConfigError."""
    mapping: dict[str, Column] = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        role, sep, source = item.partition("=")
        role = role.strip()
        if not sep or not source.strip():
            raise ConfigError(f"--columns item {item!r}: expected ROLE=COLUMN[*SCALE], e.g. position=pos_m")
        if role not in ROLES:
            raise ConfigError(f"--columns role {role!r} is not known; accepted roles: {', '.join(ROLES)}")
        name, star, scale_text = source.strip().partition("*")
        scale = 1.0
        if star:
            try:
                scale = float(scale_text)
            except ValueError as err:
                raise ConfigError(f"--columns {role}: scale {scale_text!r} is not a number") from err
        mapping[role] = Column(name.strip(), scale)
    missing = [r for r in REQUIRED if r not in mapping]
    if missing:
        raise ConfigError(f"--columns lacks {', '.join(missing)}; required roles: {', '.join(REQUIRED)}")
    return mapping


def from_arrays(
    time_s: np.ndarray,
    position_m: np.ndarray,
    input: np.ndarray,
    reference_m: np.ndarray | None = None,
    source: str = "arrays",
    period_s: float | None = None,
    added_input: np.ndarray | None = None,
) -> Recording:
    """Check and wrap arrays: equal length, finite, time increasing and uniformly sampled.

    Skipped cycles (a real-time loop that missed deadlines: every interval a whole number of
    periods) are filled, position and reference linearly, the input held (a drive holds its
    last command), and marked in ``filled``; ``prepare`` leaves out what they could corrupt.
    """
    arrays = [np.asarray(a, dtype=float) for a in (time_s, position_m, input)]
    ref = None if reference_m is None else np.asarray(reference_m, dtype=float)
    added = None if added_input is None else np.asarray(added_input, dtype=float)
    n = arrays[0].size
    if added is not None and added.shape != (n,):
        raise AnalysisError(f"{source}: added_input must be 1-D of the length of time")
    if any(a.ndim != 1 or a.size != n for a in arrays) or (ref is not None and ref.shape != (n,)):
        raise AnalysisError(f"{source}: time, position, input (and reference) must be 1-D of equal length")
    if n < 200:
        raise AnalysisError(f"{source}: {n} sample{'' if n == 1 else 's'} is too short to analyse; "
                            "need at least 200")
    for role, a in zip(("time", "position", "input"), arrays):
        if not np.all(np.isfinite(a)):
            raise AnalysisError(f"{source}: the {role} column holds non-finite values (NaN or inf)")
    dt = np.diff(arrays[0])
    if np.any(dt <= 0):
        raise AnalysisError(f"{source}: time must increase strictly (first bad sample {int(np.argmax(dt <= 0)) + 1})")
    med = float(np.median(dt))
    jitter = float(np.max(np.abs(dt - med)) / med)
    if jitter <= MAX_JITTER:
        return Recording(arrays[0], arrays[1], arrays[2], ref, source, added_input=added)
    # the period: known (a recording's cycle numbers), most intervals, or the shortest one
    for base in ((period_s,) if period_s else ()) + (med, float(np.min(dt))):
        periods = dt / base
        whole = np.round(periods)
        off = np.abs(periods - whole)
        if np.all(off <= MAX_JITTER) and whole.max() <= MAX_FILL_PERIODS:
            return _filled(arrays, ref, source, whole.astype(int), base, added)
    periods, whole = dt / med, np.round(dt / med)
    off = np.abs(periods - whole)
    bad = int(np.argmax(off > MAX_JITTER)) if np.any(off > MAX_JITTER) else int(np.argmax(whole))
    raise AnalysisError(
        f"{source}: sampling is not uniform: the interval after sample {bad} is {dt[bad]:g} s, "
        f"{periods[bad]:.3g} periods of {med:g} s; accepted: whole numbers of periods (skipped "
        f"cycles, filled) up to {MAX_FILL_PERIODS}, within {MAX_JITTER:.0%}; resample it first")


def _filled(arrays: list[np.ndarray], ref: np.ndarray | None, source: str, steps: np.ndarray,
            period_s: float, added: np.ndarray | None = None) -> Recording:
    """The uniform grid the cycle numbers imply, with the skipped cycles filled and marked."""
    t, y, u = arrays
    k = np.r_[0, np.cumsum(steps)]                 # cycle index of every sample
    grid = np.arange(int(k[-1]) + 1)
    filled = np.ones(grid.size, bool)
    filled[k] = False
    t_full = t[0] + grid * period_s
    t_full[k] = t                                  # the recorded time stamps stay exact
    hold = np.searchsorted(k, grid, side="right") - 1
    return Recording(t_full, np.interp(grid, k, y), u[hold],
                     None if ref is None else np.interp(grid, k, ref), source, filled,
                     None if added is None else added[hold])


def load_csv(path: str | Path, mapping: Mapping[str, Column]) -> Recording:
    """Read a CSV file with a header line; the columns named in ``mapping`` are used."""
    path = Path(path)
    header = _csv_header(path)
    index = {}
    for role, col in mapping.items():
        if col.name not in header:
            raise ConfigError(f"--columns {role}={col.name}: no such column in {path.name}; it has: {', '.join(header)}")
        index[role] = header.index(col.name)
    extra = [c for c in ("cycle", "flags") if c in header]   # arcdrive telemetry
    use = list(index.values()) + [header.index(c) for c in extra]
    try:
        with warnings.catch_warnings():  # a header-only file: "too short" below says it plainly
            warnings.filterwarnings("ignore", "loadtxt: input contained no data", UserWarning)
            data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=use, ndmin=2)
    except ValueError as err:
        raise AnalysisError(f"{path}: {_first_bad_value(path, header, use)}; accepted: numbers, "
                            f"{len(header)} per line as in the header") from err
    if "flags" in extra:
        data = data[_measured(data[:, -1])]
    cols = {role: data[:, k] * mapping[role].scale for k, role in enumerate(index)}
    period = None
    if "cycle" in extra and len(data) > 1:       # the grid the loop numbered its samples on
        k = len(index)
        steps = np.diff(data[:, k])
        ok = steps > 0
        if ok.any():
            period = float(np.median(np.diff(cols["time"])[ok] / steps[ok]))
    return from_arrays(cols["time"], cols["position"], cols["input"], cols.get("reference"),
                       str(path), period_s=period, added_input=cols.get("added_input"))


def _csv_header(path: Path) -> list[str]:
    """The header line's column names; AnalysisError saying plainly why there is none."""
    try:
        with path.open(newline="") as handle:
            return [h.strip() for h in next(csv.reader(handle))]
    except IsADirectoryError as err:
        raise AnalysisError(f"{path}: is a folder; accepted: a CSV file with a header line") from err
    except OSError as err:
        raise AnalysisError(f"{path}: cannot read it ({err.strerror or 'unreadable'})") from err
    except StopIteration as err:
        raise AnalysisError(f"{path}: the file is empty; accepted: a CSV file with a header line") from err
    except UnicodeDecodeError as err:
        raise AnalysisError(f"{path}: not a text file (byte {err.object[err.start]:#04x} at offset "
                            f"{err.start} is not UTF-8); accepted: a CSV file with a header "
                            "line") from err


def _first_bad_value(path: Path, header: list[str], use: list[int]) -> str:
    """Where a CSV first fails to be numbers (line numbers as an editor counts them)."""
    line = 1
    try:
        with path.open(newline="") as handle:
            for line, row in enumerate(csv.reader(handle), start=1):
                if line == 1 or not row:
                    continue
                if len(row) != len(header):
                    return f"line {line} has {len(row)} values, the header {len(header)}"
                for k in use:
                    try:
                        float(row[k])
                    except ValueError:
                        return f"line {line}, column {header[k]}: {row[k].strip()!r} is not a number"
    except UnicodeDecodeError:
        return f"after line {line} it is not text (not UTF-8)"
    return "a value is not a number"


def _measured(flags: np.ndarray) -> np.ndarray:
    """Rows of arcdrive telemetry whose position was measured at the row's own sample: a
    FEEDBACK_STALE row holds an older one (a missed answer), so it is left out and becomes a
    skipped cycle, filled and excluded like any other."""
    return (flags.astype(np.int64) & int(SampleFlags.FEEDBACK_STALE)) == 0


def load_arrow(path: str | Path, mapping: Mapping[str, Column]) -> Recording:
    """The daemon's own recording (Arrow IPC, ``record_path = "….arrow"``)."""
    from arcdrive.service.streaming.recording_files import read_recording

    path = Path(path)
    try:
        with path.open("rb") as handle:
            head = handle.read(4)
    except IsADirectoryError as err:
        raise AnalysisError(f"{path}: is a folder; accepted: a daemon recording (.arrow)") from err
    except OSError as err:
        raise AnalysisError(f"{path}: cannot read it ({err.strerror or 'unreadable'})") from err
    if not head:
        raise AnalysisError(f"{path}: the file is empty; accepted: a daemon recording (.arrow)")
    if head != ARROW_STREAM_START:
        raise AnalysisError(f"{path}: not an Arrow IPC stream; accepted: a daemon recording "
                            "(record_path = \"….arrow\"), or a CSV file named .csv")
    cols = read_recording(path)
    for role, col in mapping.items():
        if col.name not in cols:
            raise ConfigError(f"--columns {role}={col.name}: no such column in {Path(path).name}; "
                              f"it has: {', '.join(cols)}")
    keep = _measured(np.asarray(cols["flags"]))
    data = {role: np.asarray(cols[col.name], dtype=float)[keep] * col.scale
            for role, col in mapping.items()}
    cycles, t = np.asarray(cols["cycle"], dtype=float)[keep], np.asarray(cols["t_s"])[keep]
    steps = np.diff(cycles)
    period = float(np.median(np.diff(t)[steps > 0] / steps[steps > 0])) if (steps > 0).any() else None
    return from_arrays(data["time"], data["position"], data["input"], data.get("reference"),
                       str(path), period_s=period, added_input=data.get("added_input"))


LOADERS: dict[str, Callable[[str | Path, Mapping[str, Column]], Recording]] = {
    ".csv": load_csv, ".txt": load_csv, ".arrow": load_arrow}


def load(path: str | Path, mapping: Mapping[str, Column]) -> Recording:
    """Pick the loader by file suffix (CSV, or the daemon's Arrow IPC recording)."""
    suffix = Path(path).suffix.lower()
    loader = LOADERS.get(suffix)
    if loader is None:
        raise AnalysisError(f"{path}: no reader for {suffix or 'files without a suffix'}; readable: {', '.join(LOADERS)}")
    return loader(path, mapping)
