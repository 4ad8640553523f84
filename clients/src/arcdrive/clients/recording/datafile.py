"""What ``arcdrive analyze`` checks of its data before the analysis (numpy, scipy) is imported.

A wrong argument or file is refused at once: the file is there, readable and of a kind the
analysis reads; ``--columns`` is ``ROLE=COLUMN[*SCALE],...`` with the required roles; a CSV's
header has the named columns. And what the rows hold, said before the long part begins: the
runs of the record (loop time goes back where a daemon restarted, so one file of
``arcdrive record`` may hold several), and the rows without a fresh position (FEEDBACK_STALE,
of them NO_POSITION before the drive's first answer), which the analysis leaves out.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.errors import AnalysisError, ConfigError

# as the analysis's loaders and roles (arcdrive.clients.ident.recording: a test holds them equal)
READABLE = (".csv", ".txt", ".arrow")
ROLES = ("time", "position", "input", "reference", "added_input")
REQUIRED = ("time", "position", "input")
ARROW_MAGIC = b"\xff\xff\xff\xff"
_STALE, _NONE = int(SampleFlags.FEEDBACK_STALE), int(SampleFlags.NO_POSITION)


@dataclass(frozen=True, slots=True)
class Run:
    """Rows ``first_row``..``last_row`` (1-based data rows) of one daemon run's loop time."""

    first_row: int
    last_row: int
    t_first_s: float
    t_last_s: float
    stale: int = 0          # rows flagged FEEDBACK_STALE (no fresh position)
    no_position: int = 0    # of them, rows before the drive's first answer (NO_POSITION)

    @property
    def rows(self) -> int:
        return self.last_row - self.first_row + 1

    def __str__(self) -> str:
        return (f"rows {self.first_row}..{self.last_row}, loop time {self.t_first_s:.4f}.."
                f"{self.t_last_s:.4f} s")


@dataclass(frozen=True, slots=True)
class DataFile:
    """A CSV's header and what its rows hold (``runs`` empty for a daemon's .arrow file)."""

    path: Path
    header: tuple[str, ...]
    runs: tuple[Run, ...]


def column_names(text: str) -> dict[str, str]:
    """``--columns`` as {role: column name}; ConfigError saying what is accepted."""
    names: dict[str, str] = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        role, sep, source = item.partition("=")
        role = role.strip()
        if not sep or not source.strip():
            raise ConfigError(f"--columns item {item!r}: expected ROLE=COLUMN[*SCALE], e.g. position=pos_m")
        if role not in ROLES:
            raise ConfigError(f"--columns role {role!r} is not known; accepted roles: {', '.join(ROLES)}")
        name, star, scale = source.strip().partition("*")
        if star:
            try:
                float(scale)
            except ValueError:
                raise ConfigError(f"--columns {role}: scale {scale!r} is not a number") from None
        names[role] = name.strip()
    missing = [r for r in REQUIRED if r not in names]
    if missing:
        raise ConfigError(f"--columns lacks {', '.join(missing)}; required roles: {', '.join(REQUIRED)}")
    return names


def inspect(path: str | Path, names: dict[str, str]) -> DataFile:
    """Check the file and read what its rows hold (CSV: the time and flags columns only)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if path.is_dir():
        raise AnalysisError(f"{path}: is a folder; accepted: a CSV file with a header line, or "
                            "a daemon recording (.arrow)")
    if suffix not in READABLE:
        raise AnalysisError(f"{path}: no reader for {suffix or 'files without a suffix'}; "
                            f"readable: {', '.join(READABLE)}")
    try:
        handle = path.open("rb")
    except OSError as err:
        raise AnalysisError(f"{path}: cannot read it ({err.strerror or 'unreadable'})") from err
    with handle:
        head = handle.read(4)
    if not head:
        raise AnalysisError(f"{path}: the file is empty; accepted: a CSV file with a header "
                            "line, or a daemon recording (.arrow)")
    if suffix == ".arrow":
        if head != ARROW_MAGIC:
            raise AnalysisError(f"{path}: not an Arrow IPC stream; accepted: a daemon recording "
                                "(record_path = \"….arrow\"), or a CSV file named .csv")
        return DataFile(path, (), ())
    return _scan_csv(path, names)


def _scan_csv(path: Path, names: dict[str, str]) -> DataFile:
    try:
        with path.open(newline="") as handle:
            rows = csv.reader(handle)
            header = tuple(h.strip() for h in next(rows))
            for role, name in names.items():
                if name not in header:
                    raise ConfigError(f"--columns {role}={name}: no such column in {path.name}; "
                                      f"it has: {', '.join(header)}")
            k_t = header.index(names["time"])
            k_f = header.index("flags") if "flags" in header else None
            return _runs(path, header, rows, k_t, k_f)
    except StopIteration:
        raise AnalysisError(f"{path}: the file is empty; accepted: a CSV file with a header "
                            "line") from None
    except UnicodeDecodeError as err:
        raise AnalysisError(f"{path}: not a text file (byte {err.object[err.start]:#04x} at "
                            f"offset {err.start} is not UTF-8); accepted: a CSV file with a "
                            "header line") from None


def _runs(path: Path, header: tuple[str, ...], rows, k_t: int, k_f: int | None) -> DataFile:
    """Split the rows where the time column goes back (a restart); count stale rows. A value
    that is not a number is left to the analysis's reader, which names its line."""
    runs: list[Run] = []
    first = 1
    t_first = t_last = None
    stale = none = 0
    row_no = 0
    for row_no, row in enumerate(rows, start=1):
        try:
            t = float(row[k_t])
            flags = int(row[k_f]) if k_f is not None else 0
        except (ValueError, IndexError):
            continue
        if t_last is not None and t <= t_last:
            runs.append(Run(first, row_no - 1, t_first, t_last, stale, none))
            first, t_first, stale, none = row_no, None, 0, 0
        stale += bool(flags & _STALE)
        none += bool(flags & _NONE)
        if t_first is None:
            t_first = t
        t_last = t
    if t_first is not None:
        runs.append(Run(first, row_no, t_first, t_last, stale, none))
    return DataFile(path, header, tuple(runs))


def runs_text(data: DataFile) -> str:
    """Why a file of several runs is refused, and the option that picks one."""
    listed = "; ".join(f"{k} = {r}" for k, r in enumerate(data.runs, start=1))
    return (f"{data.path}: holds {len(data.runs)} runs, not one: its loop time goes back "
            f"{len(data.runs) - 1} time(s) (a daemon restart while recording); analyze one "
            f"with --segment K: {listed}")


def write_run(data: DataFile, run: Run, out: Path) -> None:
    """The header and the rows of ``run`` as a CSV file of their own."""
    with data.path.open(newline="") as src, out.open("w", newline="") as dst:
        for row_no, line in enumerate(src):
            if row_no == 0 or run.first_row <= row_no <= run.last_row:
                dst.write(line)
            elif row_no > run.last_row:
                break
