"""Where a daemon keeps the law extensions it was given, so a restart runs the learned model.

The file is the TOML of ``arcdrive.protocol.extensions_toml`` (``[[extensions]]`` tables),
replaced atomically (write beside it, fsync, rename). Writes run off the loop thread: an
augment is accepted while the axis holds position, and a slow disk must not cost it cycles.
"""
from __future__ import annotations

import logging
import os
import threading
from collections.abc import Callable
from pathlib import Path

from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.extensions_toml import from_tables, to_toml
from arcdrive.protocol.messages import BasisSpec
from arcdrive.runtime.tomlfile import read_toml

log = logging.getLogger("arcdrive.daemon")


class ExtensionStore:
    """``load()`` at start; ``save(specs)`` after each accepted LawExtensions (latest wins)."""

    def __init__(self, axis: str, path: str | None) -> None:
        self.axis, self.path = axis, Path(path) if path else None
        self._lock = threading.Lock()
        self._latest = 0
        self.writes = 0
        self.failed: str | None = None        # the last write error, for the log and tests
        self._threads: list[threading.Thread] = []

    def load(self, refusal: Callable[[tuple[BasisSpec, ...]], str] | None = None
             ) -> tuple[BasisSpec, ...]:
        """The persisted set; ConfigError naming the file if it is unreadable, malformed, or
        ``refusal`` (the axis's physical ranges) says what is wrong with a spec."""
        if self.path is None or not self.path.exists():
            return ()
        data = read_toml(self.path, f"law extensions of axis {self.axis}:")
        unknown = sorted(set(data) - {"extensions"})
        if unknown:
            raise ConfigError(f"{self.path}: {unknown[0]} is not a known key; the file holds "
                              "[[extensions]] tables only")
        specs = from_tables(data.get("extensions", []), f"{self.path}: extensions")
        why = refusal(specs) if refusal is not None else ""
        if why:
            raise ConfigError(f"{self.path}: {why}; this axis refuses the file at start (fix "
                              "or remove the spec, or the file, then start again)")
        log.info("law extensions loaded", extra={"axis": self.axis, "path": str(self.path),
                                                 "columns": len(specs)})
        return specs

    def save(self, specs: tuple[BasisSpec, ...]) -> None:
        if self.path is None:
            log.warning("law extensions not persisted: no extensions_file", extra={"axis": self.axis})
            return
        with self._lock:
            self._latest += 1
            generation = self._latest
        t = threading.Thread(target=self._write, args=(tuple(specs), generation),
                             name=f"arcdrive-extensions-{self.axis}", daemon=True)
        self._threads = [x for x in self._threads if x.is_alive()] + [t]
        t.start()

    def flush(self, timeout_s: float = 5.0) -> None:
        """Wait for pending writes (the daemon's stop, tests)."""
        for t in list(self._threads):
            t.join(timeout_s)

    def _write(self, specs: tuple[BasisSpec, ...], generation: int) -> None:
        text = to_toml(specs, f"law extensions of axis {self.axis}, written by arcdrive serve "
                              "(arcdrive augment); an empty file: none")
        with self._lock:
            if generation != self._latest:
                return                         # a newer set is on its way
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                tmp = self.path.with_name(self.path.name + ".tmp")
                with open(tmp, "w") as f:
                    f.write(text)
                    f.flush()
                    os.fsync(f.fileno())
                os.replace(tmp, self.path)
                self.writes += 1
                self.failed = None
                log.info("law extensions saved", extra={"axis": self.axis, "path": str(self.path),
                                                        "columns": len(specs)})
            except OSError as err:
                self.failed = f"{self.path}: {err.strerror}"
                log.error("law extensions not saved: %s", self.failed, extra={"axis": self.axis})
