"""The loop's garbage-collection policy (runtime/realtime.py): no full collection runs by
itself while a daemon runs; the loop runs one only while every axis is disabled, at most every
IDLE_GC_EVERY_S; the collector is given back when the daemon closes."""
from __future__ import annotations

import gc
import threading

from arcdrive.protocol import messages as m
from arcdrive.runtime import realtime
from arcdrive.service.loop import runner
from arcdrive.service.loop.clock import FakeClock
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.twin import Stage

from loop_rig import config

T = 0.4e-3


def test_quiet_gc_stops_full_collections_and_normal_gc_gives_them_back():
    before = gc.get_threshold()
    saved = realtime.quiet_gc()
    try:
        assert saved == before
        assert gc.get_threshold() == (before[0], before[1], realtime.FULL_COLLECTIONS_NEVER)
        assert gc.get_freeze_count() > 0                # what was alive is out of every scan
    finally:
        realtime.normal_gc(saved)
    assert gc.get_threshold() == before and gc.get_freeze_count() == 0


class _Watched(InProcessDrive):
    """The in-process drive, noting the axis state the loop had when each command left, and
    withholding every 7th answer (an enabled axis with a missed answer is not idle)."""

    def __init__(self, plant):
        super().__init__(plant)
        self.core, self.enabled_cycles, self.withheld, self.sent = None, 0, 0, 0

    def receive(self, timeout_s, seq=None):
        fb = super().receive(timeout_s, seq)
        if fb is not None and self.sent % 7 == 0:
            self.withheld += 1
            return None
        return fb

    def send(self, command):
        super().send(command)
        self.sent += 1
        if self.core is not None and self.core.drive_state.name == "OPERATION_ENABLED":
            self.enabled_cycles += 1


def _loop(monkeypatch, every_s):
    calls = []
    monkeypatch.setattr(runner, "IDLE_GC_EVERY_S", every_s)
    monkeypatch.setattr(realtime, "collect_full", lambda: calls.append(1) or 0)
    cfg = config("realtime")
    core = AxisCore(cfg.axes[0], T)
    slot = AxisSlot(core, _Watched(Stage()))
    slot.link.core = core
    return ControlLoop([slot], cfg.loop, FakeClock(10.0), None, cfg.stream), slot, calls


def test_a_full_collection_runs_while_every_axis_is_disabled_at_the_stated_interval(monkeypatch):
    loop, slot, calls = _loop(monkeypatch, 40 * T)     # every 40 cycles
    loop.run(threading.Event(), max_cycles=400)
    # the axis never enabled: 400 cycles / 40 = 10 intervals, the first due after 40 cycles
    assert 9 <= len(calls) <= 10


def test_no_full_collection_while_an_axis_may_ask_for_force(monkeypatch):
    loop, slot, calls = _loop(monkeypatch, 40 * T)
    slot.inbox.put((m.Enable(), 1))
    loop.run(threading.Event(), max_cycles=400)
    # the walk to OPERATION_ENABLED takes a few cycles, well before the first due time; then
    # enabled until the run's own safe stop at its end
    assert slot.link.enabled_cycles > 300 and slot.link.withheld > 40
    assert calls == []
