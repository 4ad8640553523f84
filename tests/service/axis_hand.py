"""AxisCore driven by hand, sans-IO: feedback rows built from a CiA 402 state and a position in
µm, commands given per cycle, and a stand-in law that records what the core asks of it. No
drive, no plant, no loop, no clock: every expected value in the tests that use this is derived
by hand from the row fed in."""
from __future__ import annotations

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.can.cyclic import CW_LOCKSTEP
from arcdrive.protocol.enums import DriveState
from arcdrive.service.config import load_config
from arcdrive.service.law import Command
from arcdrive.service.loop.axis import AxisCore

T = 0.4e-3
S = DriveState
EN = S.OPERATION_ENABLED


def make(lockstep: bool = True, period_s: float = T, law: dict | None = None, **axis) -> AxisCore:
    """A core of one axis ``x``; ``axis`` holds [axes.x] tables (safety, motion), ``law`` its law."""
    if law is not None:
        axis["law"] = law
    cfg = load_config({"loop": {"clock": "lockstep" if lockstep else "realtime",
                                "period_s": period_s}, "axes": {"x": axis}})
    return AxisCore(cfg.axes[0], period_s, lockstep=lockstep)


def row(sync: int, state: DriveState = EN, y_um: int = 0) -> m.DriveFeedback:
    """The drive's answer to SYNC ``sync``: its state and position (1 count = 1 µm)."""
    return m.DriveFeedback(sync & 0xFFFF, cia402.statusword(state), y_um)


class StubLaw:
    """Stands in for ``Controller``: records resets and steps; each step returns ``u_v`` (or
    the next of ``us``) with e = y - y_d and p = ``p_mps`` (or what ``answer`` computes)."""

    def __init__(self, u_v: float = 0.25, p_mps: float = 0.5, answer=None, us=None) -> None:
        self.u_v, self.p_mps, self.answer = u_v, p_mps, answer
        self.us = list(us) if us is not None else None
        self.resets: list[float] = []
        self.steps: list[tuple[float, object, float | None]] = []

    def reset(self, y0_m: float) -> None:
        self.resets.append(y0_m)

    def step(self, y_m, ref, dt_s=None) -> Command:
        self.steps.append((y_m, ref, dt_s))
        if self.answer is not None:
            return self.answer(y_m, ref)
        u = self.us[len(self.steps) - 1] if self.us is not None else self.u_v
        return Command(u, y_m - ref.y_m, self.p_mps, 0.0, 0.0)


class Hand:
    """Cycle n gets ``row(n - 1, ...)`` (the answer to the previous SYNC) unless told
    otherwise; ``sent`` are the commands, ``rows`` the telemetry rows, ``ev(n)`` the events of
    cycle n."""

    def __init__(self, core: AxisCore, n0: int = 0) -> None:
        self.core, self.n = core, n0
        self.sent: list[m.DriveCommand] = []
        self.rows: list[m.TelemetrySample | None] = []
        self._events: dict[int, list[m.Event]] = {}

    @property
    def mode(self) -> int:
        return CW_LOCKSTEP if self.core.lockstep else 0

    def cycle(self, state: DriveState | None = EN, y_um: int = 0, commands=(), fb="fresh"):
        """One cycle; ``state`` None: no answer; ``fb`` a DriveFeedback: that row instead."""
        if fb == "fresh":
            fb = None if state is None else row(self.n - 1, state, y_um)
        before = len(self.core.events)
        cmd = self.core.cycle(self.n, fb, list(commands))
        self._events[self.n] = self.core.events[before:]
        self.sent.append(cmd)
        self.rows.append(self.core.last_sample)
        self.n += 1
        return cmd

    def ev(self, n: int) -> list[m.Event]:
        return self._events[n]

    def events(self) -> dict[int, list[m.Event]]:
        return {n: e for n, e in self._events.items() if e}


def enabled(core: AxisCore, y_um: int = 0, law: StubLaw | None = None, n0: int = 0) -> Hand:
    """Enable at cycle 0 and walk a drive that answers each controlword at once: SWITCH_ON_DISABLED,
    READY_TO_SWITCH_ON, SWITCHED_ON, then OPERATION_ENABLED at cycle n0 + 3, where the loop
    closes."""
    if law is not None:
        core.controller = law
    hand = Hand(core, n0)
    hand.cycle(S.SWITCH_ON_DISABLED, y_um, [(m.Enable(), 1)])
    hand.cycle(S.READY_TO_SWITCH_ON, y_um)
    hand.cycle(S.SWITCHED_ON, y_um)
    hand.cycle(EN, y_um)
    assert core.closed and hand.n == n0 + 4
    return hand
