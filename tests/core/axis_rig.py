"""AxisCore stepped by hand, sans-IO: the core and the in-process drive around the twin, no loop,
no clock, no thread. Cycle n gets the feedback of cycle n - 1's command (lockstep)."""
from __future__ import annotations

from arcdrive.service.config import load_config
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.twin import Stage

T = 0.4e-3


def make_core(watchdog_s: float = 3 * T, **axis) -> tuple[AxisCore, InProcessDrive]:
    axis = {**axis, "safety": {"watchdog_s": watchdog_s, **axis.get("safety", {})}}
    cfg = load_config({"loop": {"clock": "lockstep"}, "axes": {"x": axis}})
    return AxisCore(cfg.axes[0], cfg.loop.period_s, lockstep=True), InProcessDrive(Stage())


class Rig:
    """``step(commands)`` runs one cycle; ``events`` are the core's, ``sent`` the commands."""

    def __init__(self, core: AxisCore, drive: InProcessDrive) -> None:
        self.core, self.drive, self.n, self.fb, self.sent = core, drive, 0, None, []

    def step(self, commands=(), feedback: bool = True):
        cmd = self.core.cycle(self.n, self.fb if feedback else None, list(commands))
        self.drive.send(cmd)
        self.fb = self.drive.receive(0.0)
        self.sent.append(cmd)
        self.n += 1
        return cmd

    def run(self, cycles: int, commands=None, dead=()):
        commands = commands or {}
        for _ in range(cycles):
            self.step(commands.get(self.n, ()), feedback=self.n not in dead)

    def new_events(self, since: int):
        return self.core.events[since:]
