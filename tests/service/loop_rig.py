"""Builders of the daemon tests: configs, an in-process loop, a scripted drive, a lockstep run."""
from __future__ import annotations

import threading

from arcdrive.protocol.enums import SampleFlags
from arcdrive.service.config import load_config
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.streaming.outbox import Outbox


def config(clock: str = "lockstep", loop: dict | None = None, **axis):
    # a 3-cycle watchdog (1.2 ms) unless a test gives its own: the thresholds these tests
    # check are stated in cycles (FAULTS.md), and a cycle is a period (split_every = 1)
    axis = {**axis, "safety": {"watchdog_s": 3 * 0.4e-3, **axis.get("safety", {})}}
    return load_config({"loop": {"clock": clock, "split_every": 1, **(loop or {})},
                        "stream": {"queue_size": 100000}, "axes": {"x": axis}})


def inprocess_loop(cfg, plant, clock, outbox: Outbox | None = None):
    core = AxisCore(cfg.axes[0], cfg.loop.period_s)
    slot = AxisSlot(core, InProcessDrive(plant))
    return ControlLoop([slot], cfg.loop, clock, outbox, cfg.stream), slot


def samples(telemetry, flag: SampleFlags | None = None):
    out = [s for t in telemetry for s in t.samples]
    return [s for s in out if flag is None or s.flags & flag]


class ScriptedDrive(InProcessDrive):
    """The real in-process drive, plus a script: ``actions[n]()`` runs when command n is sent,
    feedback is withheld for the cycles in ``dead``, and every command sent is kept."""

    def __init__(self, plant, actions=None, dead=()):
        super().__init__(plant)
        self.actions, self.dead = dict(actions or {}), dead
        self.sent, self.states = [], []
        self.n = 0

    def send(self, command):
        action = self.actions.get(self.n)
        if action is not None:
            action()
        super().send(command)
        self.sent.append(command)
        self.states.append(self.state)
        self.n += 1

    def receive(self, timeout_s, seq=None):
        fb = super().receive(timeout_s, seq)
        return None if (self.n - 1) in self.dead else fb


def drain(outbox: Outbox):
    items = []
    while (item := outbox.take(0.0)) is not None:
        items.append(item)
    return items


def scripted_run(cfg, plant, cycles, actions=None, dead=(), commands=()):
    """Lockstep in-process run; returns (slot, drive, items from the outbox)."""
    from arcdrive.service.daemon.intake import Intake
    from arcdrive.service.loop.clock import MonotonicClock

    outbox = Outbox(1_000_000)
    core = AxisCore(cfg.axes[0], cfg.loop.period_s)
    drive = ScriptedDrive(plant, dead=dead)
    slot = AxisSlot(core, drive)
    loop = ControlLoop([slot], cfg.loop, MonotonicClock(), outbox, cfg.stream)
    intake = Intake({"x": slot}, outbox, lambda: loop.n * cfg.loop.period_s)
    drive.actions = {n: (lambda f=f: f(intake, core)) for n, f in (actions or {}).items()}
    for c in commands:
        intake.submit("x", c)
    loop.run(threading.Event(), max_cycles=cycles)
    return slot, drive, drain(outbox), intake
