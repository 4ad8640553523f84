"""One axis, one cycle at a time: feedback in, drive command out. Sans-IO (no clock, no bus).

Per cycle: read the feedback (watchdog, statusword, stroke), apply queued commands (stateful
checks), run the law while the drive is in OPERATION_ENABLED and nothing is faulted, guard and
saturate u, and choose the controlword that walks the CiA 402 state machine toward the target.
Force is applied only in OPERATION_ENABLED with no fault; every other path sends u = 0.
"""
from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.can.cyclic import CW_LOCKSTEP
from arcdrive.protocol.can.horizon import FeedbackParams
from arcdrive.protocol.enums import ControlLaw, DriveState, EventKind, Fault, Reason, fault_names
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.protocol.codec import TYPE_OF
from arcdrive.protocol.errors import CommandRejected, DecodeError, TrajectoryError
from arcdrive.service.config import AxisConfig
from arcdrive.service.law import Controller, make_law
from arcdrive.service.loop.refs import Decel, HoldAt, Segment
from arcdrive.service.loop.split import SplitMaster
from arcdrive.service.loop.split_axis import SplitAxis
from arcdrive.service.safety import extension_ranges
from arcdrive.service.safety.link_fault import LinkFault
from arcdrive.service.safety.validate import reason_of, reject, validate
from arcdrive.service.trajectory import MoveSequence, Sine, Stroke, TrajectorySample

ENABLED, DISABLED = DriveState.OPERATION_ENABLED, DriveState.SWITCH_ON_DISABLED
RESET_WINDOW_CYCLES = 50   # cycles a drive gets to leave FAULT after a fault reset
                               # follows the measured position to this (what an Enable holds)
HELD_KEPT = 5              # split: the drive's last answers' horizon held, named in its fault
HELD_LOW = 125             # split: SYNCs (50 ms); a drive streamed to holds >= 234 ahead
MAX_DELAY_CYCLES = 2       # a measurement at most this many cycles older than the command it
                           # closes the loop with is acted on; an older one (after a pause) is
                           # not: beyond 2 cycles of delay the sampled loop has no margin left
                           # at the law's gains (law/robust.py, ks_max)


def stop_decel_m_s2(y_d_m: float, v_mps: float, stroke: Stroke, safety) -> float:
    """The deceleration of a Stop from (y_d, v): ``safety.stop_decel_m_s2``, or harder where
    that would carry y_d past the stroke, v²/(2·room), up to ``safety.a_max_m_s2``. Every
    accepted trajectory keeps its acceleration within a_max and its positions within the
    stroke, so braking at a_max always ends inside it (a sinusoid at Aω² ≤ a_max stops before
    its own extreme)."""
    decel = safety.stop_decel_m_s2
    if v_mps == 0.0:
        return decel
    room_m = stroke.max_m - y_d_m if v_mps > 0.0 else y_d_m - stroke.min_m
    needed = v_mps * v_mps / (2.0 * room_m) if room_m > 0.0 else math.inf
    return min(max(decel, needed), max(decel, safety.a_max_m_s2))


class AxisCore(SplitAxis):
    def __init__(self, cfg: AxisConfig, period_s: float, *, lockstep: bool = False,
                 extensions: tuple[m.BasisSpec, ...] = (),
                 on_extensions: Callable[[tuple[m.BasisSpec, ...]], None] | None = None) -> None:
        """``extensions``: the law extensions to start with (persisted ones); ``on_extensions``
        is told each set accepted from a LawExtensions command (the daemon persists it)."""
        self.cfg, self.period_s = cfg, period_s
        self.set_lockstep(lockstep)
        self.law = ControlLaw[cfg.law]
        self.extensions: tuple[m.BasisSpec, ...] = tuple(extensions)
        self._on_extensions = on_extensions
        self.controller = self._controller(self.law)
        self.stroke = Stroke(cfg.safety.stroke_min_m, cfg.safety.stroke_max_m)
        self.drive_state = DriveState.NOT_READY
        self.target = DISABLED
        self.faults = Fault.NONE
        self.y_m: float | None = None         # last measured position
        self._held = None                     # the law's last Command, held through missed cycles
        self.ref = None                       # last TrajectorySample used
        self.segment: Segment | None = None
        self.closed = False                   # the law is running (OPERATION_ENABLED, no fault)
        self.missed = 0                       # consecutive cycles without fresh feedback
        self._missed_s = 0.0                  # the time those cycles span
        self.answer_missed = False            # this cycle's row is FEEDBACK_STALE (_record_row)
        self.stale = 0                        # frames dropped: their SYNC was not newer
        self.late = 0                         # frames not acted on: older than MAX_DELAY_CYCLES
        self.armed = False                    # watchdog armed by the first feedback
        self._n_fb = 0                        # cycle of the last fresh feedback (watchdog)
        self._m_fb: int | None = None         # grid index of the last fresh measurement
        self._fresh_at: int | None = None     # this cycle's fresh measurement's grid index
        self._sent: deque[tuple[float, F]] = deque(maxlen=4)   # (u, its flags), last cycles
        self._u_out = 0.0
        self._at = 0                          # grid index of this cycle's y_d
        self.saturated_cycles = 0
        self.events: list[m.Event] = []       # drained by the runner
        self._prev_cw = 0
        self._reset_left = 0
        self._cleared_at = 0                  # the cycle of the last ClearFault
        self._drive_ran = -1                  # split: the newest SYNC the drive said it ran
        self._started = -1                    # split: the newest start a trajectory was given
        self._drive_held: deque[tuple[int, int]] = deque(maxlen=HELD_KEPT)  # its (SYNC, held)
        self.held_low = 0                     # split: answers of a drive holding < HELD_LOW
        self._unconfirmed: Segment | None = None  # split: a trajectory the drive has not begun
        self.restarted_segments = 0           # split: trajectories begun later than planned
        self._m_law = 0                       # grid index of the law's previous measurement
        self._last_sample: m.TelemetrySample | None = None
        self._r_last = -1                     # grid index of the last telemetry row
        self._shutdown = False                # safe_stop asked: SHUTDOWN event not sent yet
        self.split_ok = False                 # the link carries the split exchange (runner)
        self.split_every = 1                  # split: periods between two exchanges (runner)
        self._split: SplitMaster | None = None
        self._split_prev: int | None = None   # SYNC of the last sample adapted on
        self._open_hold: Segment | None = None  # the split exchange's reference while open
        self._n = 0                           # this cycle's grid index
        self._gains_for: FeedbackParams | None = None   # what _gains_wire was made from
        self._gains_wire: m.HorizonGains | None = None
        self._fault_from = 0                  # the first SYNC of the faults now active
        self.split_rows: list[m.TelemetrySample] = []   # drained by the runner
        self.lost_samples = 0                 # SYNCs the drive ran whose sample never came
        self.own_stop_samples = 0             # samples the drive ran without horizon (underruns)

    def set_lockstep(self, lockstep: bool) -> None:
        """The cycle semantics the commands ask of the drive (``protocol.can.cyclic``):
        lockstep (feedback of SYNC n is the position at n + 1, no delay) or synchronous (the
        position at SYNC n; the command of cycle n acts from n, computed from n - 1)."""
        self.lockstep = lockstep
        self._lag = 0 if lockstep else 1
        self._cw_mode = CW_LOCKSTEP if lockstep else 0

    # ---- state -------------------------------------------------------------------------------
    @property
    def state(self) -> DriveState:
        return DriveState.FAULT if self.faults else self.drive_state

    def raise_fault(self, fault: Fault, t_s: float, text: str, sync: int | None = None) -> None:
        """``sync``: the drive's SYNC the fault began at (a backfilled sample), else this cycle."""
        if not self.faults:                   # the first SYNC whose command carries it
            self._fault_from = self._n if sync is None else sync
        elif sync is not None:                # the drive's answer told it first, its
            self._fault_from = min(self._fault_from, sync)   # samples when it began
        if fault & ~self.faults:
            self.faults |= fault
            self.events.append(m.Event(t_s, EventKind.FAULT_RAISED, faults=fault, text=text[:200]))
        self._open_loop()

    def _open_loop(self) -> None:
        self.closed, self.segment, self.target = False, None, DISABLED

    # ---- commands ----------------------------------------------------------------------------
    def safe_stop(self) -> None:
        """Zero force and walk the drive to SWITCH_ON_DISABLED from the next cycle on, which
        announces it (a SHUTDOWN event: a waiting client learns why its trajectory ended)."""
        self._open_loop()
        self._shutdown = True

    @property
    def idle(self) -> bool:
        """No force may be asked for: the target is disabled and the loop is open (a missed
        answer does not make an enabled axis idle)."""
        return self.target is DISABLED and not self.closed

    @property
    def stopped(self) -> bool:
        """Safe to leave: the drive reports disabled (or cannot be reached at all)."""
        return self.drive_state in (DISABLED, DriveState.NOT_READY, DriveState.FAULT) or self.missed > 0

    def apply(self, msg: object, seq: int, t_s: float, n: int) -> None:
        """Apply one command (already decoded and validated statelessly); answer with an Event."""
        if isinstance(msg, LinkFault):        # from the daemon (ownership watch), not a client
            self.raise_fault(msg.fault, t_s, msg.text)
            return
        kind = TYPE_OF.get(type(msg))
        try:
            validate(msg, self.cfg.safety)
            self._apply(msg, n)
        except (CommandRejected, TrajectoryError) as err:
            reason = reason_of(err) if isinstance(err, CommandRejected) else Reason.INFEASIBLE
            self.events.append(m.Event(t_s, EventKind.COMMAND_REJECTED, reason=reason,
                                       command=kind, command_seq=seq, text=str(err)[:200]))
            return
        self.events.append(m.Event(t_s, EventKind.COMMAND_ACCEPTED, command=kind, command_seq=seq))

    def _apply(self, msg: object, n: int) -> None:
        if isinstance(msg, m.EmergencyStop):
            self.raise_fault(Fault.EMERGENCY_STOP, n * self.period_s, "emergency stop")
        elif isinstance(msg, m.ClearFault):
            if self.faults or self.drive_state is DriveState.FAULT:
                self.events.append(m.Event(n * self.period_s, EventKind.FAULT_CLEARED,
                                           faults=self.faults or Fault.DRIVE_FAULT))
            self.faults, self._reset_left = Fault.NONE, RESET_WINDOW_CYCLES
            self._cleared_at = n              # samples of SYNCs before it: the cleared faults'
            self.missed, self._missed_s, self._n_fb = 0, 0.0, n   # the watchdog counts afresh
            self._open_loop()                 # back to disabled: never straight to motion
        elif isinstance(msg, m.Disable):
            self._open_loop()
        elif isinstance(msg, m.Enable):
            self._not_faulted()
            self._drive_answered(n)
            self.target = ENABLED
        elif isinstance(msg, m.SelectLaw):
            if self.target is ENABLED or self.drive_state is ENABLED:
                raise reject(Reason.NOT_ALLOWED_IN_STATE, "SelectLaw is accepted only while disabled")
            self.law = ControlLaw(msg.law)
            self.controller = self._controller(self.law)
        elif isinstance(msg, m.ResetEstimates):
            self.controller.reset(self.y_m if self.y_m is not None else 0.0)
        elif isinstance(msg, m.LawExtensions):
            self._extend(msg.specs, n)
        else:
            self._trajectory(msg, n)

    # ---- the control-law seam ----------------------------------------------------------------
    def _controller(self, law: ControlLaw) -> Controller:
        """``law`` with the configured gains (when it is the configured law) and the axis's
        extensions, if the law takes them (a PID keeps them for the next adaptive law)."""
        gains = self.cfg.law_gains if law.name == self.cfg.law else {}
        controller = Controller(make_law(law, gains, where=f"axes.{self.cfg.name}.law",
                                         sample_period_s=self.period_s))
        if self.extensions and controller.law.supports_extensions:
            controller.extend(self.extensions)
        return controller

    def _extend(self, specs: tuple[m.BasisSpec, ...], n: int) -> None:
        """LawExtensions: accepted while disabled or holding position, never mid-trajectory."""
        if not self.controller.law.supports_extensions:
            raise reject(Reason.UNSUPPORTED, f"law {self.law.name} takes no law extensions; "
                         "select DCARC1 or DCARC2 first")
        if self.closed and self.segment is not None and self.segment.active(n):
            raise reject(Reason.BUSY, "a trajectory is running; law extensions are accepted "
                         "while the axis is disabled or holding (send Hold or wait for its end)")
        extension_ranges.check(specs, self.cfg.safety, self.period_s)
        self.extensions = tuple(specs)
        if self.closed:                       # holding: the θ̂ adapted so far carries over
            self.controller.extend(self.extensions)
        else:
            self.controller = self._controller(self.law)
        if self._on_extensions is not None:
            self._on_extensions(self.extensions)

    def _drive_answered(self, n: int) -> None:
        """Enable needs a drive. One that has not answered within the watchdog time of the
        daemon's start is refused; before that it is waited for, the watchdog timed from the
        Enable (FEEDBACK_WATCHDOG if it stays silent)."""
        if self.armed:
            return
        if n * self.period_s >= self.cfg.safety.watchdog_s - 1e-12:
            raise reject(Reason.NOT_ALLOWED_IN_STATE, f"no drive has answered on axis "
                         f"{self.cfg.name!r} since the daemon started (state NOT_READY): start "
                         "the drive or twin, check its link, and enable once `arcdrive status` "
                         "shows SWITCH_ON_DISABLED")
        self.armed, self._n_fb = True, n

    def _not_faulted(self) -> None:
        if self.faults:
            raise reject(Reason.FAULT_ACTIVE, "clear the faults first with: arcdrive control "
                                              f"clear-fault; active: {fault_names(self.faults)}")

    def _trajectory(self, msg: object, n: int) -> None:
        self._not_faulted()
        if self.target is not ENABLED:
            raise reject(Reason.NOT_ALLOWED_IN_STATE, f"{type(msg).__name__} needs an enabled "
                                                      f"axis; the axis is {self.state.name}")
        # split: the drive may have run SYNCs past n on its own clock (after a silence) with
        # the elements it held, and runs on by itself once its master is silent for
        # SILENCE_S: the trajectory starts that long after the newest SYNC it is known to
        # have run, so that the command carrying it reaches the drive before its start
        # however slow this cycle is, up to SILENCE_S (computing a new horizon takes a few ms)
        start = self._split_start(n) if self._split is not None else n
        before = self.segment if self.closed and start > n else None
        ref = self.ref if self.closed and self.ref is not None else None
        if before is not None:
            ref = before.sample(start)
        y_d = ref.y_m if ref is not None else (self.y_m or 0.0)
        moving = ref is not None and (ref.v_mps != 0.0 or ref.a_mps2 != 0.0)
        # a Hold and a Stop begin from the state at their start (again at a later one:
        # Segment.restart)
        anchor = self._hold_from if isinstance(msg, m.Hold) else \
            self._stop_from if isinstance(msg, m.Stop) else None
        if anchor is not None:
            traj = anchor(ref if ref is not None else TrajectorySample(0.0, y_d, 0.0, 0.0, True))
        elif moving:
            raise reject(Reason.BUSY, "the axis is moving; send Stop or Hold before a new trajectory")
        elif isinstance(msg, m.Sinusoid):
            if abs(msg.offset_m - y_d) > self.cfg.motion.start_tolerance_m:
                raise reject(Reason.INFEASIBLE, f"Sinusoid offset_m = {msg.offset_m!r} is "
                             f"{abs(msg.offset_m - y_d):.3g} m from y_d = {y_d:.6g} m; accepted: "
                             f"within {self.cfg.motion.start_tolerance_m} m (Move there first)")
            traj = Sine(msg.amplitude_m, msg.omega_rad_s, msg.offset_m, msg.duration_s,
                        self.cfg.motion.sine_ramp_s).checked(self.stroke)
        else:
            moves = (msg,) if isinstance(msg, m.Move) else msg.moves
            traj = MoveSequence(y_d, moves, initial_dwell_s=0.0, stroke=self.stroke)
        if before is not None:
            before.begun(n)                   # only its own SYNCs from n on are sampled now
        self.segment = Segment(traj, self.period_s, start if before else None, before, anchor,
                               commanded=True)
        self._unconfirmed = self.segment      # split (now or once the drive answers): until it runs

    @staticmethod
    def _hold_from(ref: TrajectorySample) -> HoldAt:
        return HoldAt(ref.y_m)

    def _stop_from(self, ref: TrajectorySample) -> Decel:
        """Stop: from y_d and ẏ_d at its start to rest (``stop_decel_m_s2``)."""
        return Decel(ref.y_m, ref.v_mps,
                     stop_decel_m_s2(ref.y_m, ref.v_mps, self.stroke, self.cfg.safety))

    # ---- the cycle ---------------------------------------------------------------------------
    def cycle(self, n: int, fb: m.DriveFeedback | None,
              commands: list[tuple[object, int]] = ()) -> m.DriveCommand:
        """One control cycle at grid index n (SYNC n): feedback, then ``(command, seq)`` pairs,
        then the command, in named steps.

        The feedback's seq says which SYNC's position it is (``arcdrive.protocol.can.cyclic``):
        lockstep, the position one T_s after SYNC s (so at grid s + 1 = n); synchronous, the
        position latched at SYNC s (normally n - 1). The law compares it with y_d at that same
        grid index and differences it over the grid time since its previous measurement, so a
        skipped deadline or a late frame never distorts e or its velocity. Without a fresh
        measurement the last command is held (as a drive holds its setpoint) and the law is not
        stepped; the watchdog counts the time since the last fresh one.
        """
        t_s = n * self.period_s
        # the periods this cycle stands for (a pause of the master's own is not the drive's)
        self._step_s = min(max(n - self._n, 1), self.split_every) * self.period_s
        self._n = n
        if self._shutdown:
            self._shutdown = False
            self.events.append(m.Event(t_s, EventKind.SHUTDOWN, text="the daemon is stopping: "
                                       "axis disabled at 0 V"))
        flags = self._take_feedback(n, fb, t_s)
        if type(fb) is m.DriveHorizonFeedback and self._split is not None:
            self._split_samples(fb, n)
        for msg, seq in commands:
            self.apply(msg, seq, t_s, n)
        if self._splits() and (self.y_m is not None or self._split is not None):
            return self._split_cycle(n)       # once split, the exchange stays split
        u, e, p, y_d = self._control(n)
        if self.closed:
            flags |= self._guard(n, u, e, p)
            u = self._u_out
        if self.faults:
            flags |= F.FAULT
        cmd = m.DriveCommand(seq=n & 0xFFFF, controlword=self._controlword() | self._cw_mode,
                             u_v=u if self.closed else 0.0)
        self._record_row(n, cmd.u_v, e, p, y_d, flags)
        return cmd

    def _take_feedback(self, n: int, fb: m.DriveFeedback | None, t_s: float) -> F:
        """Watchdog and freshness: a frame whose SYNC is not newer than the last one taken is
        stale (a duplicate, an overtaken frame) and counts as none."""
        if type(fb) is m.DriveHorizonFeedback and (self._split is None
                                                   or fb.sync < self._split.start_n):
            self.stale += 1                   # a split answer to another exchange than ours
            fb = None                         # (a master before this one, a late frame)
        if fb is not None:
            # the split answer names its SYNC on the grid (the drive may run ahead of the
            # master's own grid when it ran on by itself); the plain one echoes the u16 seq
            sync = fb.sync if type(fb) is m.DriveHorizonFeedback else n - ((n - fb.seq) & 0xFFFF)
            at = sync + (1 if self.lockstep else 0)
            if self._m_fb is not None and at <= self._m_fb:
                self.stale += 1
                fb = None
            elif n - at > MAX_DELAY_CYCLES and type(fb) is not m.DriveHorizonFeedback:
                # taken before a pause of the loop: u computed from it would act that much
                # later, a delay the gains are not made for; hold, and SYNC n brings a new one
                self.late += 1
                if not self.armed:            # a drive answers: its silence is timed from now
                    self.armed, self._n_fb = True, n
                fb = None
        if fb is None:
            self._fresh_at = None
            if not self.armed:
                return F.NONE
            self.missed += 1
            self._missed_s += self._step_s
            # split: the drive runs on its horizon, so what counts is how long the drive was
            # silent while the master ran, not a pause of the master's own (it sends first)
            silent_s = self._missed_s if self._split_running else (n - self._n_fb) * self.period_s
            # latched while force may be asked for; a disabled axis only counts the silence
            # (a drive that is still connecting), and Enable then faults at once if it lasts
            if silent_s >= self.cfg.safety.watchdog_s - 1e-12 and self.target is ENABLED:
                self.raise_fault(Fault.FEEDBACK_WATCHDOG, t_s, f"no drive feedback for "
                                 f"{silent_s * 1e3:.1f} ms (safety.watchdog_s = "
                                 f"{self.cfg.safety.watchdog_s * 1e3:g} ms)")
            return F.NONE                     # the row's FEEDBACK_STALE: _record_row
        self._n_fb, self._m_fb, self._fresh_at = n, at, at
        if type(fb) is m.DriveHorizonFeedback:
            self._drive_ran = fb.sync
            self._drive_held.append((fb.sync, fb.held))
            if fb.held < HELD_LOW and self._split_running:
                self.held_low += 1
        self._feedback(fb, t_s)
        return F.NONE

    def idle_command(self, n: int) -> m.DriveCommand:
        """0 V, and the controlword the axis's state asks for (disable once faulted)."""
        return m.DriveCommand(seq=n & 0xFFFF, controlword=self._controlword() | self._cw_mode,
                              u_v=0.0)

    def _control(self, n: int) -> tuple[float, float, float, float]:
        """The law's step on a fresh measurement (else its last command, held): u, e, p, y_d."""
        y_here = self.y_m if self.y_m is not None else 0.0
        if not (self.state is ENABLED and self.target is ENABLED and self.y_m is not None):
            self.closed = False
            return 0.0, 0.0, 0.0, y_here
        self._at = at = self._fresh_at if self._fresh_at is not None else n - self._lag
        if not self.closed:               # close the loop at the current position
            self.controller.reset(self.y_m)
            self.closed = True
            self._m_law, self._held = at - 1, None
            if self.segment is None:
                self.segment = Segment(HoldAt(self.y_m), self.period_s)
        if self.segment is None:          # Disable/Enable cycles keep y_d where it was
            self.segment = Segment(HoldAt(self.ref.y_m if self.ref else self.y_m), self.period_s)
        if self._fresh_at is not None or self._held is None:
            self.ref = ref = self.segment.sample(at)
            span = max(at - self._m_law, 1)
            self._m_law = at
            # loop time at the measurement, not trajectory time: an extension periodic in t
            # keeps its phase from one trajectory to the next
            try:
                self._held = self.controller.step(self.y_m, ref._replace(t_s=at * self.period_s),
                                                  span * self.period_s if span != 1 else None)
            except Exception as err:  # noqa: BLE001 - this axis stops; the loop and others run
                self.raise_fault(Fault.LAW_ERROR, n * self.period_s,
                                 f"the {self.law.name} law raised {type(err).__name__}: {err}")
                self._held = None
                return 0.0, 0.0, 0.0, y_here
        cmd = self._held
        return cmd.u_V, cmd.e_m, cmd.p_mps, self.ref.y_m

    def _guard(self, n: int, u: float, e: float, p: float) -> F:
        """NaN guard, following-error window and saturation on the law's output."""
        t_s = n * self.period_s
        flags = F.NONE
        if not all(map(math.isfinite, (u, e, p))):
            self.raise_fault(Fault.NON_FINITE_INPUT, t_s, f"the law returned u = {u!r}")
            self._u_out = 0.0
            return flags
        window = self.cfg.safety.tracking_error_max_m
        if abs(e) > window:
            self.raise_fault(Fault.TRACKING_ERROR, t_s, f"|e| = {abs(e) * 1e6:.1f} µm is beyond "
                             f"safety.tracking_error_max_m = {window * 1e6:g} µm")
            self._u_out = 0.0
            return flags
        limit = self.cfg.safety.u_limit_v
        if abs(u) > limit:
            u = math.copysign(limit, u)
            flags |= F.SATURATED
            self.saturated_cycles += 1
        self._u_out = u
        flags |= F.ENABLED
        if self.segment is not None and self.segment.active(self._at):   # y_d's own grid index
            flags |= F.TRAJECTORY_ACTIVE
        return flags

    def _record_row(self, n: int, u: float, e: float, p: float, y_d: float, flags: F) -> None:
        """The telemetry row of grid index r = n - lag: y_d, y and e at r, and the u in force
        from r on (the command of cycle r) with that command's flags (ENABLED, SATURATED,
        FAULT), so that a recording's rows are consistent in time in either cycle semantics.

        A row whose y is not the position at r is FEEDBACK_STALE: once a drive has answered,
        the answer to SYNC r was not in by the deadline of the command computed from it (lost,
        late, or dropped as stale). That row is the loop's one definition of a missed answer
        (``answer_missed``, counted in Status ``missed_feedback``)."""
        self.answer_missed = False
        command_flags = F.ENABLED | F.SATURATED | F.FAULT
        self._sent.append((u, flags & command_flags))
        r = n - self._lag
        if r <= self._r_last:                 # no new sample: the first SYNC only latches
            self._last_sample = None
            return
        self._r_last = r
        u_r, flags_r = self._sent[-1 - self._lag] if len(self._sent) > self._lag else (0.0, F.NONE)
        flags = (flags & ~command_flags) | flags_r
        if self.armed and self._fresh_at != r:
            flags |= F.FEEDBACK_STALE
            self.answer_missed = True
        if self.y_m is None:                  # nothing measured yet: say so, invent nothing
            flags |= F.FEEDBACK_STALE | F.NO_POSITION
        self._last_sample = m.TelemetrySample(r & 0xFFFF_FFFF, r * self.period_s, y_d,
                                              self.y_m or 0.0, e, u_r, p, flags)

    def _feedback(self, fb: m.DriveFeedback | m.DriveHorizonFeedback, t_s: float) -> None:
        self.missed, self._missed_s, self.armed = 0, 0.0, True
        if getattr(fb, "faults", Fault.NONE) & Fault.COMMAND_HORIZON_EXHAUSTED \
                and self._reset_left <= 0:    # not an answer sent before the fault reset took
            self.raise_fault(Fault.COMMAND_HORIZON_EXHAUSTED, t_s, "the drive's horizon ran "
                             "out (no command for longer than it covers) and the drive stopped "
                             "the axis itself")
        try:
            self.drive_state = cia402.state_of(fb.statusword)
        except DecodeError as err:
            self.raise_fault(Fault.DRIVE_FAULT, t_s, str(err))
            return
        self.y_m = fb.y_m
        if self.drive_state not in (DriveState.FAULT, DriveState.FAULT_REACTION_ACTIVE):
            self._reset_left = 0
        elif self._reset_left <= 0 and not self.faults & Fault.COMMAND_HORIZON_EXHAUSTED:
            self.raise_fault(Fault.DRIVE_FAULT, t_s, "the drive reports FAULT")
        if not self.stroke.min_m <= self.y_m <= self.stroke.max_m:
            self.raise_fault(Fault.STROKE_LIMIT, t_s, f"y = {self.y_m:.6g} m is outside the soft "
                             f"stroke [{self.stroke.min_m}, {self.stroke.max_m}] m")

    def _controlword(self) -> int:
        target = ENABLED if self.target is ENABLED and not self.faults else DISABLED
        if self.drive_state is DriveState.FAULT and self._reset_left > 0 and not self.faults:
            self._reset_left -= 1
            cw = 0 if self._prev_cw & cia402.CW_FAULT_RESET else cia402.CW_FAULT_RESET
        elif self.drive_state in (DriveState.FAULT, DriveState.NOT_READY,
                                  DriveState.FAULT_REACTION_ACTIVE):
            cw = cia402.CW_DISABLE_VOLTAGE
        elif self.drive_state is DriveState.READY_TO_SWITCH_ON and target is ENABLED:
            cw = cia402.CW_SWITCH_ON          # via SWITCHED_ON, each step of the walk visible
        else:
            cw = cia402.controlword_toward(self.drive_state, target)
        self._prev_cw = cw
        return cw

    @property
    def last_sample(self) -> m.TelemetrySample | None:
        return self._last_sample

    def estimates(self, t_s: float) -> m.Estimates | None:
        params = self.controller.parameters()
        if not params:
            return None
        return m.Estimates(t_s, tuple(m.ThetaEntry(p.name, p.unit, float(p.value), float(p.min),
                                                   float(p.max)) for p in params))
