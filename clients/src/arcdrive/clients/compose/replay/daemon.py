"""arcdrive's own law as a daemon config runs it: ``[axes.<n>.law]`` name and gains, and the law
extensions the daemon would load from its ``extensions_file`` at start."""
from __future__ import annotations

from pathlib import Path

from arcdrive.protocol.errors import ConfigError
from arcdrive.service.config import load_config
from arcdrive.service.daemon.extensions import ExtensionStore
from arcdrive.service.law import Controller, make_law
from arcdrive.service.trajectory.base import TrajectorySample


class DaemonLaw:
    """The axis's law (DCARC1, DCARC2, PID) with the config's gains; ``step`` returns u_V."""

    def __init__(self, config: str | Path, sample_period_s: float, axis: str | None = None) -> None:
        cfg = load_config(config)
        if abs(cfg.loop.period_s - sample_period_s) > 0.01 * sample_period_s:
            raise ConfigError(f"{config}: loop.period_s = {cfg.loop.period_s:g} s, but the recording is "
                              f"sampled every {sample_period_s:g} s; replay a recording of that daemon")
        names = [a.name for a in cfg.axes]
        if axis is None and len(names) > 1:
            raise ConfigError(f"{config}: {len(names)} axes ({', '.join(names)}); name one: daemon:CONFIG.toml#AXIS")
        if axis is not None and axis not in names:
            raise ConfigError(f"{config}: no axis {axis!r}; it has: {', '.join(names)}")
        ax = cfg.axis(axis or names[0])
        extensions = ExtensionStore(ax.name, ax.extensions_file).load()
        # as the axis builds it (service/loop/axis.py): the law, then its extensions if it takes them
        self._controller = Controller(make_law(ax.law, ax.law_gains, where=f"axes.{ax.name}.law",
                                               sample_period_s=cfg.loop.period_s))
        if extensions and self._controller.law.supports_extensions:
            self._controller.extend(extensions)
        else:
            extensions = ()
        self.name = f"daemon {ax.law} (axis {ax.name}" + (f", {len(extensions)} law extensions)" if extensions else ")")
        self.law_name, self.extensions = ax.law, extensions

    def reset(self, y0_m: float, v0_mps: float = 0.0) -> None:
        self._controller.reset(y0_m)

    def step(self, y_m: float, ref: TrajectorySample) -> float:
        return self._controller.step(y_m, ref).u_V
