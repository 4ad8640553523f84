"""Column names and file names of a recording (documented in ``arcdrive.clients.recording``)."""
from __future__ import annotations

from pathlib import Path

from arcdrive.runtime.recording import TELEMETRY_COLUMNS  # noqa: F401 (re-exported)

ESTIMATES_SUFFIX = ".estimates.csv"
SUMMARY_SUFFIX = ".summary.json"


def _beside(path: Path, suffix: str) -> Path:
    path = Path(path)
    stem = path.name[: -len(path.suffix)] if path.suffix else path.name
    return path.with_name(stem + suffix)


def estimates_path(telemetry_path: Path) -> Path:
    """``run.csv`` -> ``run.estimates.csv``."""
    return _beside(telemetry_path, ESTIMATES_SUFFIX)


def summary_path(telemetry_path: Path) -> Path:
    """``run.csv`` -> ``run.summary.json``."""
    return _beside(telemetry_path, SUMMARY_SUFFIX)


def estimates_columns(names: tuple[str, ...]) -> tuple[str, ...]:
    cols = ["seq", "t_s"]
    for name in names:
        cols += [name, f"{name}_min", f"{name}_max"]
    return tuple(cols)
