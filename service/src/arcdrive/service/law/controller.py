"""A law together with its explicit state: ``Controller.step(y_m, ref) -> Command``.

The law itself is pure (``law.step(state, y, ref) -> (state, command)``); this object only
keeps the latest state where a loop, a test or a monitor can read it.
"""
from __future__ import annotations

from typing import Any

from arcdrive.protocol.errors import ConfigError
from arcdrive.service.law.command import Command
from arcdrive.service.law.dcarc import Dcarc, DcarcConfig
from arcdrive.service.law.pid import Pid, PidConfig
from arcdrive.service.trajectory.base import TrajectorySample

LAW_NAMES = ("DCARC1", "DCARC2", "PID")


def make_law(name: str, **config: Any) -> Dcarc | Pid:
    """The law called ``name`` (one of LAW_NAMES) with the paper's settings, changed by ``config``."""
    if name == "DCARC1":
        return Dcarc(DcarcConfig.dcarc1(**config))
    if name == "DCARC2":
        return Dcarc(DcarcConfig.dcarc2(**config))
    if name == "PID":
        return Pid(PidConfig(**config))
    raise ConfigError(f"law = {name!r}; accepted: {', '.join(LAW_NAMES)}")


class Controller:
    def __init__(self, law: Dcarc | Pid, y0_m: float = 0.0) -> None:
        self.law = law
        self.state = law.initial_state(y0_m)

    def reset(self, y0_m: float) -> None:
        self.state = self.law.initial_state(y0_m)

    def step(self, y_m: float, ref: TrajectorySample, dt_s: float | None = None) -> Command:
        """``dt_s`` only when the time since the previous step was not one T_s."""
        self.state, command = self.law.step(self.state, y_m, ref, dt_s)
        return command

    @property
    def theta(self) -> tuple[float, ...] | None:
        """theta_hat for adaptive laws, None for the PID."""
        return getattr(self.state, "theta", None)
