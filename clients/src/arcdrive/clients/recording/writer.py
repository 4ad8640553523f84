"""RecordWriter: telemetry and estimates CSV, one write(2) per message (see package doc)."""
from __future__ import annotations

import os
from pathlib import Path

from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.messages import Estimates, Telemetry
from arcdrive.runtime import recording
from arcdrive.clients.recording.format import estimates_columns, estimates_path


def _open(path: Path) -> int:
    try:
        return os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    except OSError as err:
        raise ConfigError(f"cannot write {path}: {err.strerror}; choose a writable --out") from err


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:  # a regular file takes it in one call; the loop only guards short writes
        view = view[os.write(fd, view):]


class RecordWriter:
    """Writes ``path`` (telemetry) and, from the first Estimates on, its estimates file."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.estimates_path = estimates_path(self.path)
        self._fd = _open(self.path)
        _write_all(self._fd, recording.csv_header().encode())
        self._est_fd: int | None = None
        self.theta_names: tuple[str, ...] | None = None
        self.theta_units: dict[str, str] = {}
        self.samples = self.batches = self.estimates = self.estimates_skipped = 0

    def write_telemetry(self, seq: int, telemetry: Telemetry, limit: int | None = None) -> int:
        """Append the batch (its first ``limit`` samples if given); returns samples written."""
        samples = telemetry.samples if limit is None else telemetry.samples[:max(limit, 0)]
        if not samples:
            return 0
        _write_all(self._fd, recording.csv_rows(seq, samples).encode())
        self.samples += len(samples)
        self.batches += 1
        return len(samples)

    def write_estimates(self, seq: int, estimates: Estimates) -> bool:
        """Append one row; False (and counted) if θ's names differ from the first message's."""
        names = tuple(e.name for e in estimates.theta)
        if self.theta_names is None:
            self.theta_names = names
            self.theta_units = {e.name: e.unit for e in estimates.theta}
            self._est_fd = _open(self.estimates_path)
            _write_all(self._est_fd, (",".join(estimates_columns(names)) + "\n").encode())
        elif names != self.theta_names:
            self.estimates_skipped += 1
            return False
        assert self._est_fd is not None
        fields = [str(seq), repr(estimates.t_s)]
        for e in estimates.theta:
            fields += [repr(e.value), repr(e.min), repr(e.max)]
        _write_all(self._est_fd, (",".join(fields) + "\n").encode())
        self.estimates += 1
        return True

    def close(self) -> None:
        for fd in (self._fd, self._est_fd):
            if fd is not None:
                os.close(fd)
        self._fd, self._est_fd = -1, None

    def __enter__(self) -> RecordWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._fd >= 0:
            self.close()
