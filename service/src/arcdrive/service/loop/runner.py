"""The timed loop: every axis, every cycle, against absolute deadlines (or in lockstep).

Real time: the daemon is the cycle master. Between two deadlines the loop blocks until the
answer to its last SYNC is in (``DriveLink.wait_answer``, up to ``spin_s`` before the deadline),
then sleeps to the deadline t0 + n T. At the deadline it takes the newest feedback that has
arrived, whatever it is (normally the answer to SYNC n - 1), runs the axis and sends command n,
which is SYNC n: the drive steps over the grid time since SYNC n - 1, latches and answers
(``arcdrive.protocol.can.cyclic``). So every command leaves at its deadline: a late answer is
taken one cycle later and never delays the next command. The command leaves first; the
streams' bookkeeping follows it. An overrun skips to the next future deadline
(``timing.Schedule``), and the drive's plant follows the skip.
Split (``loop.split``): once every axis runs the split exchange, a cycle comes every
``split_every`` periods, without the spin: each drive runs the SYNCs between on its own
position from the horizon it holds and the next answer carries all their samples.
Lockstep: no deadlines; each cycle waits (up to ``lockstep_timeout_s``) for the feedback that
answers the previous command, so the twin advances exactly one T_s per cycle.

Streams leave through the ``Outbox`` (bounded, never blocking, drops counted). Every exit path
(stop request, fault, exception) ends with u = 0 and the drive disabled.
"""
from __future__ import annotations

import dataclasses
import queue
import threading
from collections.abc import Callable
from dataclasses import dataclass, field

from arcdrive.protocol import messages as m
from arcdrive.runtime import realtime
from arcdrive.protocol.enums import Fault, SampleFlags
from arcdrive.protocol.errors import EncodeError
from arcdrive.service.config import ClockMode, LoopConfig, StreamConfig
from arcdrive.service.drive.base import DriveLink
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.clock import Clock
from arcdrive.service.loop.timing import Schedule, TimingReport, TimingStats
from arcdrive.service.streaming.outbox import Outbox

STOP_CYCLES_MAX = 50        # cycles the safe stop may take to see the drive disabled
COMMANDS_PER_CYCLE = 8      # more wait for the next cycle, so a flood cannot stall the loop
IDLE_GC_EVERY_S = 60.0      # a full garbage collection at most this often, only while every
                            # axis is disabled (protocol.realtime.quiet_gc: none runs by itself)


@dataclass
class AxisSlot:
    core: AxisCore
    link: DriveLink
    inbox: queue.SimpleQueue = field(default_factory=queue.SimpleQueue)   # (command, seq)
    urgent: queue.SimpleQueue = field(default_factory=queue.SimpleQueue)  # E-stop, Disable, Stop
    # the safety key's own channel, read here every cycle (daemon/safety_tap.py): (command, seq)
    safety: Callable[[], list[tuple[object, int]]] | None = None
    sent_seq: int | None = None
    batch: list = field(default_factory=list)


class ControlLoop:
    def __init__(self, axes: list[AxisSlot], cfg: LoopConfig, clock: Clock,
                 outbox: Outbox | None = None, stream: StreamConfig | None = None) -> None:
        self.axes, self.cfg, self.clock, self.outbox = axes, cfg, clock, outbox
        self.stream = stream or StreamConfig()
        self.stats = TimingStats(cfg.period_s)
        self.n = 0
        self._prev_n = -1                     # the previous cycle's grid index
        self.t0_s: float | None = None        # the grid's origin on the clock, once running
        self._deadline_s = 0.0
        self.lockstep = cfg.clock is ClockMode.LOCKSTEP
        for slot in axes:
            slot.core.set_lockstep(self.lockstep)
            slot.core.split_ok = cfg.split and slot.link.horizon
            slot.core.split_every = cfg.split_every
        self.running = threading.Event()      # set once the first cycle has run
        self._est_every = max(1, round(1.0 / (self.stream.estimates_rate_hz * cfg.period_s)))
        self._status_every = max(1, round(1.0 / (self.stream.status_rate_hz * cfg.period_s)))

    def run(self, stop: threading.Event, max_cycles: int | None = None) -> TimingReport:
        """Run until ``stop`` is set (or ``max_cycles``), then stop safely; return the timing."""
        sched = Schedule(self.cfg.period_s, self.clock.now_s())
        self.t0_s = sched.t0_s                # cycle n's deadline is t0 + n T (Status.t_s = n T)
        self._gc_due_s = self.clock.now_s() + IDLE_GC_EVERY_S
        stopping = 0
        step, split = 1, False
        try:
            while True:
                if not stopping and (stop.is_set() or (max_cycles is not None and self.n >= max_cycles)):
                    for slot in self.axes:
                        slot.core.safe_stop()
                    stopping = 1
                if not self.lockstep:
                    self._deadline_s = sched.deadline_s
                    if not split:             # split, an answer waits for the deadline: no
                        self._await_answers(sched.deadline_s - self.cfg.spin_s)   # wake-up
                    # split, the command's leaving time is not the drive's SYNC: no spin
                    self.clock.sleep_until(sched.deadline_s, exact=not split)
                    self.stats.start(self.clock.now_s(), sched.deadline_s, step)
                    self.n = sched.n
                else:
                    self.stats.start(self.clock.now_s(), self.clock.now_s())
                self._cycle(self.n)
                if self.lockstep:
                    self.n += 1
                else:
                    split = self._split_now()
                    step = self.cfg.split_every if split else 1
                    skipped = sched.finish(self.clock.now_s(), step)
                    self.stats.end(skipped)
                    if skipped:
                        self._flag_overrun()
                self._emit_batches()      # after the flag: the batch's last cycle may be the one
                if stopping:
                    if all(s.core.stopped for s in self.axes) or stopping >= STOP_CYCLES_MAX:
                        break
                    stopping += 1
                elif all(s.core.idle for s in self.axes) and self.clock.now_s() >= self._gc_due_s:
                    realtime.collect_full()       # no force is asked for: a stall is harmless
                    self._gc_due_s = self.clock.now_s() + IDLE_GC_EVERY_S
                self.running.set()
        except BaseException:
            for slot in self.axes:
                slot.link.disable(self.n + 1)
            raise
        finally:
            self._flush()
        return self.stats.report()

    def _cycle(self, n: int) -> None:
        for slot in self.axes:
            core = slot.core
            fb = None
            if slot.sent_seq is not None:
                fb = self._answer(slot.link, slot.sent_seq)
            commands, urgent = [], []
            while not slot.urgent.empty():    # E-stop, Disable, Stop: never rationed, and what
                urgent.append(slot.urgent.get_nowait())   # was queued before them goes first
            if slot.safety is not None:       # read last: a stop that came during this
                urgent += slot.safety()       # cycle's wait for the answer is still applied in it
            while not slot.inbox.empty() and (urgent or len(commands) < COMMANDS_PER_CYCLE):
                commands.append(slot.inbox.get_nowait())
            commands += urgent
            cmd = core.cycle(n, fb, commands)
            try:
                slot.link.send(cmd)
            except EncodeError as err:        # a defect of ours: this axis stops, the rest runs
                core.raise_fault(Fault.LAW_ERROR, n * core.period_s,
                                 f"the drive command could not be encoded: {err}")
                cmd = core.idle_command(n)
                slot.link.send(cmd)
            slot.sent_seq = cmd.seq
            if core.answer_missed:
                self.stats.missed_feedback += 1
        for slot in self.axes:                 # bookkeeping after every command has left
            self._stream(slot, n)
        self._prev_n = n

    def _await_answers(self, until_s: float) -> None:
        """Real time, before the deadline: block until each axis's answer to its last SYNC is
        in, or ``until_s``; the frames stay in the links for the cycle to take."""
        for slot in self.axes:
            left = until_s - self.clock.now_s()
            if left <= 0.0:
                return
            if slot.sent_seq is not None:
                slot.link.wait_answer(slot.sent_seq, left)

    def _answer(self, link: DriveLink, seq: int):
        """The drive's answer to SYNC ``seq``. Lockstep: wait for it. Real time: the newest
        frame that has arrived by the deadline (that answer, an older one, or none)."""
        if self.lockstep:
            return link.receive(self.cfg.lockstep_timeout_s, seq)
        return link.receive(0.0)

    def _stream(self, slot: AxisSlot, n: int) -> None:
        core, name = slot.core, slot.core.cfg.name
        if core.split_rows:
            slot.batch.extend(core.split_rows)
            core.split_rows.clear()
        if core.last_sample is not None:
            slot.batch.append(core.last_sample)
        out = self.outbox
        if out is None:
            core.events.clear()
            return
        while core.events:
            out.offer("events", name, core.events.pop(0))
        if self._due(n, self._est_every):
            est = core.estimates(n * self.cfg.period_s)
            if est is not None:
                out.offer("estimates", name, est)
        if self._due(n, self._status_every):
            out.offer("status", name, self.status(core))

    def _due(self, n: int, every: int) -> bool:
        """A multiple of ``every`` is in (previous cycle's n, n]: what is due every so many
        periods is due once, whatever the cycle's step."""
        return n // every != self._prev_n // every

    def _split_now(self) -> bool:
        """Every axis runs the split exchange: the next cycle is ``split_every`` periods on
        (the drives run the SYNCs between from their horizons), else one."""
        return not self.lockstep and all(slot.core.exchange_split for slot in self.axes)

    def status(self, core: AxisCore) -> m.Status:
        return m.Status(t_s=self.n * self.cfg.period_s, state=core.state, faults=core.faults,
                        law=core.law, stats=self.stats.loop_stats())

    def _flag_overrun(self) -> None:
        """OVERRUN on the sample of the cycle that overran (the skip is known only at its end,
        so a full batch leaves after this, in ``_emit_batches``)."""
        for slot in self.axes:
            if slot.batch:
                s = slot.batch[-1]
                slot.batch[-1] = dataclasses.replace(s, flags=s.flags | SampleFlags.OVERRUN)

    def _emit_batches(self) -> None:
        for slot in self.axes:
            self._send_batches(slot)

    def _send_batches(self, slot: AxisSlot, flush: bool = False) -> None:
        """Telemetry of ``telemetry_batch`` samples each, the rest kept for the next message
        (a split cycle brings ``split_every`` rows at once); ``flush``: the rest goes too."""
        n = self.stream.telemetry_batch
        while len(slot.batch) >= n or (flush and slot.batch):
            if self.outbox is not None:
                self.outbox.offer("telemetry", slot.core.cfg.name, m.Telemetry(tuple(slot.batch[:n])))
            del slot.batch[:n]

    def _flush(self) -> None:
        for slot in self.axes:
            if self.outbox is not None:
                while slot.core.events:
                    self.outbox.offer("events", slot.core.cfg.name, slot.core.events.pop(0))
            self._send_batches(slot, flush=True)
