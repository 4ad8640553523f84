"""The drive side of the cyclic exchange, sans-IO: the one CiA 402 drive emulation that every
drive which is not hardware runs (the twin's zenoh and CAN nodes, the daemon's in-process
drive). It holds the state machine, the command in force and the latched position around any
plant with ``step(u_V) -> y_m`` (one sample T_s, zero-order hold).

The master (the daemon) numbers its cycles: command seq n is SYNC n, sent at the deadline
t0 + n T_s. Two cycle semantics, chosen by the master in every command through controlword
bit 14 (manufacturer specific, ``CW_LOCKSTEP``):

- **Synchronous** (bit clear; CiA 402 cyclic synchronous modes, as with SYNC or EtherCAT
  distributed clocks). At SYNC n the drive (1) holds the command in force over the samples
  elapsed since the previous SYNC, counted on the master's grid as seq n - seq n-1, so that a
  late frame never slows the plant's clock and a skipped deadline advances it by the time
  that really passed; (2) latches the position and answers it with seq n: *the feedback with
  seq n is the position at SYNC n*; (3) takes command n as the one in force from SYNC n on.
  So the command of cycle n is computed from the position of SYNC n-1, one cycle earlier.
- **Lockstep** (bit set): command n is applied for exactly one sample and the position after
  it is answered with seq n (the position one T_s after SYNC n): an ideal sampled loop with
  no computation delay, as the paper's simulation, for experiments that must repeat exactly.

A SYNC whose seq is not ahead of the previous one (a duplicate, or a frame overtaken by its
successor) steps nothing and answers the latched position again; the first SYNC after start
only latches. A silence of the master longer than ``MAX_CATCH_UP_SAMPLES`` is stepped for that
long only (a real drive's own watchdog would have stopped it by then).

The drive's own safety input (``safety``), beside the cyclic exchange, as safe torque off is
wired to a drive and not through its controller: EMERGENCY_STOP takes the force away at once
and latches FAULT, which only the master's fault reset clears (a master that missed the stop
cannot walk the drive back to enabled); DISABLE takes it to SWITCH_ON_DISABLED (zero force).
Both act before the next SYNC, so the samples stepped over a silence of the master apply
u = 0. STOP is the master's: a drive that only holds u has no trajectory to decelerate.

**The split exchange** (``DriveHorizon``, synchronous only; ``protocol.can.horizon``). The
command carries a horizon instead of u: at each SYNC j the drive latches its position and
computes u[j] itself (``HorizonLaw``), from the element of SYNC j. A SYNC that arrives after
a silence steps every sample in between the same way, from the elements the drive held: what
a drive on its own clock would have done, sample by sample, never one u held over the gap.
The command's own elements load at its SYNC, before u of that SYNC is computed. Every sample
is kept (``SampleRing``) until the master acknowledges it, and each answer
(``DriveHorizonFeedback``) carries the oldest unacknowledged ones. A horizon that runs out
ends in the drive's own stop and then FAULT with COMMAND_HORIZON_EXHAUSTED in the answer's
``faults``, until the master's fault reset. A master whose SYNC numbering goes back from its
last command's by more than ``OVERTAKEN_WINDOW`` (a new master) starts a new horizon and a
new ring; commands behind the drive's own grid, late after it ran on by itself, are the same
master's and load.
"""
from __future__ import annotations

from typing import Protocol

from arcdrive.protocol.can import cia402
from arcdrive.protocol.can.backfill import RING_SAMPLES, SampleRing
from arcdrive.protocol.can.horizon import Element, HorizonLaw, params_of
from arcdrive.protocol.enums import DriveSampleFlags, DriveState, Fault, MessageType
from arcdrive.protocol.messages.drive import POSITION_M_PER_COUNT, DriveCommand, DriveFeedback
from arcdrive.protocol.messages.horizon import (
    BACKFILL_MAX, DriveHorizon, DriveHorizonFeedback, DriveSample, HorizonGains)

CW_LOCKSTEP = 1 << 14           # controlword bit 14 (manufacturer specific): lockstep cycle
MAX_CATCH_UP_SAMPLES = 250      # 0.1 s: a longer silence of the master steps this many only
SEQ_MOD = 1 << 16               # DriveCommand.seq is a u16
OVERTAKEN_WINDOW = 64           # SYNCs this far behind the last one are stale, not a restart
SILENCE_S = 0.010               # a split drive's master silent this long (wall time): the drive
                                # runs on by itself (``run_on``), from the horizon it holds


def samples_since(seq: int, previous: int | None) -> int | None:
    """Samples between SYNC ``previous`` and SYNC ``seq`` on the master's u16 grid: None for a
    duplicate or a frame overtaken by its successor (up to ``OVERTAKEN_WINDOW`` behind); a
    seq further behind is a restarted master, whose first SYNC steps one sample."""
    if previous is None:
        return 0
    ahead = (seq - previous) % SEQ_MOD
    if ahead == 0 or SEQ_MOD - ahead <= OVERTAKEN_WINDOW:
        return None
    return ahead if ahead < SEQ_MOD // 2 else 1


class Plant(Protocol):
    def step(self, u_V: float) -> float: ...


class CyclicDrive:
    def __init__(self, plant: Plant, y0_m: float = 0.0) -> None:
        self.plant = plant
        self.state = cia402.drive_event(DriveState.NOT_READY, cia402.DriveEvent.SELF_TEST_DONE)
        self.controlword = 0
        self.u_V = 0.0                     # the command in force (zero-order hold)
        self.seq = 0                       # seq of the latest command received
        self._pending: DriveCommand | DriveHorizon | None = None   # received, in force from its SYNC on
        self._sync_seq: int | None = None  # seq of the latest SYNC acted on
        self.commands = self.syncs = self.samples = 0
        self.last_applied_V = 0.0          # what the last sample applied
        self.position_counts = round(y0_m / POSITION_M_PER_COUNT)   # latched at the last SYNC
        self._now_counts = self.position_counts                     # the plant's, now
        self._ahead = 0                    # samples already stepped past the latched SYNC
        self.enabled_seen = False          # OPERATION_ENABLED was reached at least once
        self.law: HorizonLaw | None = None # the split exchange's drive half, once asked for
        self._refused_before = (0, 0)      # overtaken, discontinuous: by the laws replaced
        self.ring: SampleRing[DriveSample] = SampleRing()
        self.split = False                 # the last command was a DriveHorizon
        self.grid: int | None = None       # its SYNC on the master's grid
        self.drive_faults = Fault.NONE     # raised by the drive itself, until a fault reset
        # DriveHorizons received since the last SYNC, oldest first: each loads at its own SYNC
        # while a late batch is caught up, as a drive that had received them in time would
        self._horizons: list[tuple[int, list[Element], HorizonGains, int, int]] = []
        self._cmd_sync: int | None = None  # SYNC of the newest DriveHorizon taken
        self._own = 0                      # samples run on the drive's own clock since a SYNC
        self._echo = 0                     # seq of the last DriveHorizon: its answer echoes it

    @property
    def refused(self) -> tuple[int, int]:
        """Horizon commands refused since this drive started, (overtaken, discontinuous):
        those of every split law it has run, the one it runs included."""
        a, b = self._refused_before
        return (a, b) if self.law is None else (a + self.law.overtaken, b + self.law.discontinuous)

    def command(self, cmd: DriveCommand | DriveHorizon,
                elements: list[Element] | None = None) -> None:
        """RPDO1 received: the controlword moves the state machine now; the voltage waits for
        its SYNC (synchronous) or is applied by it (lockstep). A DriveHorizon's elements may
        come separately (``elements``: a node that decoded them as columns)."""
        if type(cmd) is DriveHorizon:
            self._horizons.append((cmd.sync, elements if elements is not None else [
                Element(e.y_d_m, e.v_d_m_s, e.u_a_v, e.h_v, e.g_v_per_m) for e in cmd.elements],
                cmd.gains, cmd.start, cmd.ack))
        was = self.state
        self.state = cia402.next_state(self.state, cmd.controlword, self.controlword)
        if was is DriveState.FAULT and self.state is not DriveState.FAULT:
            self.drive_faults = Fault.NONE
        self.controlword, self.seq, self._pending = cmd.controlword, cmd.seq, cmd
        self.enabled_seen |= self.state is DriveState.OPERATION_ENABLED
        self.commands += 1

    @property
    def pending(self) -> bool:
        """A command came since the last SYNC."""
        return self._pending is not None

    def sync(self) -> DriveFeedback | DriveHorizonFeedback:
        """SYNC: step the plant as the semantics above say, latch, answer."""
        cmd, self._pending = self._pending, None
        self.syncs += 1
        if isinstance(cmd, DriveHorizon):
            return self._split_sync(cmd)
        self.split = False
        self._horizons.clear()
        if cmd is None or cmd.controlword & CW_LOCKSTEP:
            if cmd is not None:            # lockstep: this command, one sample, then latch
                self.u_V, self._sync_seq = cmd.u_v, cmd.seq
            self._ahead = 0                # (SYNC without a command: one sample, held)
            self._step(1)
        else:
            k = samples_since(cmd.seq, self._sync_seq)
            if k is None:                  # stale: the latched position again
                return self.feedback()
            if k:
                self._step(min(k, MAX_CATCH_UP_SAMPLES) - self._ahead)
            self._ahead = 0
            self._sync_seq, self.u_V = cmd.seq, cmd.u_v
        self.position_counts = self._now_counts
        return self.feedback()

    def _split_sync(self, cmd: DriveHorizon) -> DriveFeedback | DriveHorizonFeedback:
        """SYNC of the split exchange (see above), on the master's grid (``sync``, u64)."""
        # a new master numbers its SYNCs afresh: behind the last command's, not behind the
        # drive's grid, which a drive that ran on by itself has moved past the commands that
        # were late (they come in order, and load as the same master's)
        restart = self._cmd_sync is not None and cmd.sync + OVERTAKEN_WINDOW < self._cmd_sync
        if not self.split or self.law is None or self.grid is None or restart:
            self._refused_before = self.refused
            self.law, self.ring, self._ahead = HorizonLaw(params_of(cmd.gains)), SampleRing(), 0
            self.grid, self._own = cmd.sync - 1, 0          # a new master: its grid from here
        if restart or self._cmd_sync is None or cmd.sync > self._cmd_sync:
            self._cmd_sync = cmd.sync
        self.split, self._echo = True, cmd.seq
        if cmd.ack:
            self.ring.ack(cmd.ack - 1)
        if cmd.sync <= self.grid:          # the drive ran this SYNC already (on its own clock,
            self._load_due(cmd.sync)       # or a duplicate): its later elements are what is new
            return self.feedback()
        k = cmd.sync - self.grid
        # every sample of the silence, as a drive on its own clock would have run them (a
        # bound below that would jump the law's SYNC past the plant's time: y_d ahead of y),
        # up to a ring's worth (1 s), then this SYNC
        syncs = list(range(self.grid + 1, self.grid + min(k, RING_SAMPLES)))
        for j in syncs + [cmd.sync]:
            if self._ahead:
                self._ahead = 0            # prepare() stepped this sample already
            else:
                self._step(1)
            self._load_due(j)
            self._run(j)
        self._sync_seq, self.grid, self._own = cmd.seq, cmd.sync, 0
        self.position_counts = self._now_counts
        return self.feedback()

    def _load_due(self, j: int) -> None:
        """Every horizon received whose SYNC has come by SYNC j, oldest first."""
        assert self.law is not None
        while self._horizons and self._horizons[0][0] <= j:
            sync, elements, gains, start, ack = self._horizons.pop(0)
            self.law.load(sync, elements, params_of(gains), start, ack)

    def run_on(self, silent_s: float) -> int:
        """The master has been silent for ``silent_s`` (a node's own watchdog, from
        ``SILENCE_S`` on): run the samples of that time not run yet on the drive's own clock,
        from the horizon held, the own stop and its fault included, as a drive on its own
        clock would have by now, and at rest after the fault, its samples kept. Returns the
        samples run (0 unless split)."""
        if not self.split or self.law is None or self.grid is None:
            return 0
        due = min(int(silent_s / self.law.params.period_s) - self._own, RING_SAMPLES)
        run = 0
        while run < due:
            if self._ahead:
                self._ahead = 0
            else:
                self._step(1)
            self.grid += 1
            self._run(self.grid)
            run += 1
        self._own += run
        self._sync_seq = ((self._sync_seq or 0) + run) % SEQ_MOD
        self.position_counts = self._now_counts
        return run

    def _run(self, j: int) -> None:
        """u of SYNC j, from the position now, by the drive's own law."""
        law = self.law
        assert law is not None                # _split_sync made it
        counts = self._now_counts
        flags = DriveSampleFlags.NONE
        y_d = counts * POSITION_M_PER_COUNT
        if self.state is not DriveState.OPERATION_ENABLED:
            law.idle(j)
            u = 0.0
        else:
            step = law.step(j, counts * POSITION_M_PER_COUNT)
            u, y_d = step.u_v, step.y_d_m
            flags = DriveSampleFlags.ENABLED
            if step.stopping:
                flags |= DriveSampleFlags.OWN_STOP
            if abs(u) >= law.params.u_limit_v:
                flags |= DriveSampleFlags.SATURATED
            if law.exhausted:
                self.drive_faults |= Fault.COMMAND_HORIZON_EXHAUSTED
                self.fault()
                u, flags = 0.0, DriveSampleFlags.OWN_STOP
        self.u_V = u
        self.ring.push(DriveSample(j, counts, y_d, u, flags))

    def prepare(self) -> None:
        """After answering a synchronous SYNC: step the next sample under the command now in
        force, so that the next SYNC (normally one sample later) is answered without
        integrating first. Only takes work off the answer's path; the result is the same."""
        if self._ahead == 0 and self._sync_seq is not None and not self.controlword & CW_LOCKSTEP:
            self._step(1)
            self._ahead = 1

    def exchange(self, cmd: DriveCommand | DriveHorizon) -> DriveFeedback | DriveHorizonFeedback:
        """RPDO1 and SYNC together (the zenoh drive command carries its SYNC); call
        ``prepare`` once the answer has left."""
        self.command(cmd)
        return self.sync()

    def _step(self, samples: int) -> None:
        for _ in range(samples):
            u = self.u_V if self.state is DriveState.OPERATION_ENABLED else 0.0
            y = self.plant.step(u)
            self.last_applied_V = u
            self.samples += 1
            self._now_counts = round(y / POSITION_M_PER_COUNT)

    def feedback(self) -> DriveFeedback | DriveHorizonFeedback:
        if self.split and self.grid is not None and self.law is not None:
            return DriveHorizonFeedback(
                seq=self._echo, statusword=cia402.statusword(self.state),
                position_counts=self.position_counts, sync=self.grid,
                held=min(self.law.remaining(self.grid + 1), 0xFFFF), start=self.law.start,
                faults=self.drive_faults,
                samples=self.ring.pending(BACKFILL_MAX))
        return DriveFeedback(seq=self._sync_seq if self._sync_seq is not None else self.seq,
                             statusword=cia402.statusword(self.state),
                             position_counts=self.position_counts)

    def statusword(self) -> int:
        return cia402.statusword(self.state)

    def safety(self, kind: MessageType) -> bool:
        """The safety input (see above); True when it changed the drive's state."""
        before = self.state
        if kind is MessageType.EMERGENCY_STOP:
            self.fault()
        elif kind is MessageType.DISABLE:
            self.state = cia402.next_state(self.state, cia402.CW_DISABLE_VOLTAGE, self.controlword)
        return self.state is not before

    def fault(self) -> None:
        """An internal fault (a test's injected one): FAULT until a fault reset."""
        s = cia402.drive_event(self.state, cia402.DriveEvent.FAULT_DETECTED)
        self.state = cia402.drive_event(s, cia402.DriveEvent.FAULT_REACTION_DONE)
