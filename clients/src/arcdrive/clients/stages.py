"""A long command's stages on a terminal: the stage's name, a bar over the stages, the time.

    with Stages(("load", "fit", "write")) as stages:
        stages.begin("load")
        ...

Drawn with tqdm on stderr, redrawn twice a second so the clock moves through a long stage;
nothing is drawn when stderr is not a terminal (a pipe, a test, CI), so output stays clean.
"""
from __future__ import annotations

import sys
import threading
from collections.abc import Sequence
from typing import TextIO

REDRAW_S = 0.5


class Stages:
    def __init__(self, names: Sequence[str], stream: TextIO | None = None,
                 enabled: bool | None = None) -> None:
        """``enabled``: None draws only on a terminal."""
        self.names = tuple(names)
        self.stream = stream or sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self._bar = None
        self._done = threading.Event()
        self._thread: threading.Thread | None = None
        self._started = False

    def __enter__(self) -> Stages:
        if self.enabled:
            from tqdm import tqdm

            tqdm.monitor_interval = 0       # no monitor thread: this class redraws itself
            width = max(len(n) for n in self.names)
            self._bar = tqdm(total=len(self.names), file=self.stream, leave=False,
                             bar_format=f"{{desc:<{width}}} {{bar:20}} stage {{n_fmt}}/"
                                        "{total_fmt} [{elapsed}]")
            self._thread = threading.Thread(target=self._redraw, name="stages", daemon=True)
            self._thread.start()
        return self

    def begin(self, name: str) -> None:
        """Stage ``name`` starts (the previous one is done)."""
        if self._bar is None:
            return
        if self._started:
            self._bar.update(1)
        self._started = True
        self._bar.set_description_str(name)

    def _redraw(self) -> None:
        while not self._done.wait(REDRAW_S):
            self._bar.refresh()

    def __exit__(self, *exc: object) -> None:
        self._done.set()
        if self._thread is not None:
            self._thread.join()
        if self._bar is not None:
            self._bar.close()
