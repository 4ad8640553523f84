"""The split exchange of one axis (``loop/split.py``, ``protocol/can/horizon.py``): the part
of ``AxisCore`` that streams the horizon, takes the drive's samples back and adapts on them.
Sans-IO, as the rest of the core; ``AxisCore`` holds the state it reads and writes.

Each exchange the master sends the horizon of SYNC n on (``SplitMaster.elements``); the drive
closes u_s on its own position at every SYNC and answers with the samples it ran, which come
back in order and once each. Each sample is adapted on (eq. 31, 29) with the φ_d its element
was made from and becomes a telemetry row of measured values. A trajectory accepted while the
drive runs its horizon starts after the newest SYNC the drive reported, and again later if the
drive ran its first SYNCs with what came before.
"""
from __future__ import annotations

import math

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.can.cyclic import SILENCE_S
from arcdrive.protocol.can.horizon import FeedbackParams, HorizonFrame, gains_of
from arcdrive.protocol.enums import DriveSampleFlags as DS
from arcdrive.protocol.enums import DriveState, Fault
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.protocol.limits import VOLTAGE_MAX_V
from arcdrive.service.loop.refs import HoldAt, Segment
from arcdrive.service.loop.split import SplitMaster

OPEN_HOLD_TOLERANCE_M = 10e-6  # split, axis without force: the hold streamed to the drive
                               # follows the measured position to this (what an Enable holds)

_OWN_STOP, _D_ENABLED, _D_SATURATED = int(DS.OWN_STOP), int(DS.ENABLED), int(DS.SATURATED)
_FAULT, _ENABLED, _SATURATED = int(F.FAULT), int(F.ENABLED), int(F.SATURATED)
_TRAJECTORY_ACTIVE = int(F.TRAJECTORY_ACTIVE)


class SplitAxis:
    """``AxisCore``'s split exchange (mixed into it)."""

    @property
    def exchange_split(self) -> bool:
        """The exchange with the drive is split: the drive runs every SYNC from its horizon."""
        return self._split is not None

    @property
    def _split_running(self) -> bool:
        return self._split is not None and self.closed

    def _splits(self) -> bool:
        return self.split_ok and not self.lockstep and getattr(self.controller.law, "splits", False)

    def _may_close(self) -> bool:
        on = DriveState.OPERATION_ENABLED
        return self.state is on and self.target is on and self.y_m is not None

    def _split_cycle(self, n: int) -> HorizonFrame | m.DriveCommand:
        """The split exchange: the horizon of SYNC n on; the drive computes u. An open loop
        (disabled, faulted) sends a hold at the last position, which the drive, not enabled,
        does not apply: the exchange stays split, so its samples keep coming."""
        law = self.controller.law
        if self._split is None:               # the row of SYNC n - 1, as the plain loop makes it
            self._record_row(n, 0.0, 0.0, 0.0, self.y_m, F.NONE)
            self._split, self._split_prev = SplitMaster(law, every=self.split_every), None
            self._split.start(n)
        else:
            self._last_sample = None          # the rows are the drive's samples
        if self._split.law is not law:
            self._split = SplitMaster(law, every=self.split_every).succeed(self._split, n)
        if self._may_close():
            if not self.closed:               # close the loop at the current position
                self.controller.reset(self.y_m)
                self.closed, self._split_prev = True, None
                if self.segment is None:
                    self.segment = Segment(HoldAt(self.y_m), self.period_s)
            if self.segment is None:          # Disable/Enable cycles keep y_d where it was
                self.segment = Segment(HoldAt(self.ref.y_m if self.ref else self.y_m),
                                       self.period_s)
            segment = self.segment
        else:
            self.closed = False
            y_here = self.y_m if self.y_m is not None else 0.0
            if self._open_hold is None or abs(self._open_hold.trajectory.y_m - y_here) \
                    > OPEN_HOLD_TOLERANCE_M:  # a stage coasting after a disable: the drive
                self._open_hold = Segment(HoldAt(y_here), self.period_s)   # enables there
            segment = self._open_hold
        if self.closed:
            self._open_hold = None
        try:
            flat, worst = self._split.elements(n, segment, self.controller.state.theta,
                                               self.period_s)
        except Exception as err:  # noqa: BLE001 - this axis stops; the loop and others run
            self.raise_fault(Fault.LAW_ERROR, n * self.period_s,
                             f"the {self.law.name} law raised {type(err).__name__}: {err}")
            return self.idle_command(n)
        if not worst <= VOLTAGE_MAX_V:
            self.raise_fault(Fault.NON_FINITE_INPUT, n * self.period_s,
                             f"the law's model compensation reached |u_a| = {worst!r} V "
                             f"(the wire carries at most {VOLTAGE_MAX_V} V)")
            return self.idle_command(n)
        if self.closed:
            self.ref, self._at = self.segment.sample(n), n
            if self._unconfirmed is not self.segment:
                self.segment.begun(n)         # what came before it is not sampled again
        # a late answer loses no row here (its samples come with the next one): no row is
        # FEEDBACK_STALE, so none counts as missed; the answers' lateness is the link's
        # answer_latency
        self.answer_missed = False
        safety = self.cfg.safety
        prm = FeedbackParams(law.config.k1_per_s, law.config.robust, safety.u_limit_v,
                             self.period_s, self.stroke.min_m, self.stroke.max_m,
                             safety.stop_decel_m_s2, safety.a_max_m_s2)
        start = (segment.start_n or 0) if segment.commanded else 0   # 0: the loop's own hold
        head = m.DriveHorizon(seq=n & 0xFFFF, controlword=self._controlword(), sync=n,
                              ack=self._split.ack, start=start, gains=self._gains(prm),
                              elements=())
        return HorizonFrame(head, flat, self._split.keep_from)

    def _gains(self, prm: FeedbackParams) -> m.HorizonGains:
        if self._gains_for != prm:
            self._gains_for, self._gains_wire = prm, gains_of(prm)
        return self._gains_wire

    def _split_samples(self, fb: m.DriveHorizonFeedback, n: int) -> None:
        """The drive's samples: adaptation on each, its telemetry row, the tracking window."""
        split, law = self._split, self.controller.law
        t_s = n * self.period_s
        lost_before = split.reassembly.lost
        samples = split.reassembly.take(fb.samples)
        self._confirm_start(fb, samples, n)
        e_max = self.cfg.safety.tracking_error_max_m
        for s in samples:                     # flags as ints here: an IntFlag operation
            y, y_d, sync, dflags = s.y_m, s.y_d_m, s.sync, int(s.flags)   # costs µs
            e, p, flags = y - y_d, 0.0, 0
            if dflags & _OWN_STOP:            # the drive's own stop is the fault's, never a
                self.own_stop_samples += 1    # trajectory's end (a waiting client hears it)
                flags |= _FAULT
                if sync >= self._cleared_at:  # not a cleared one's
                    held = " ".join(f"{h}@{k}" for k, h in self._drive_held)
                    self.raise_fault(Fault.COMMAND_HORIZON_EXHAUSTED, sync * self.period_s,
                                     f"the drive had no horizon for SYNC {sync} and stopped "
                                     f"the axis itself (SYNCs held@SYNC by its last answers: "
                                     f"{held or 'none'}; last command: SYNC {split.sent_at})",
                                     sync)
            enabled = dflags & _D_ENABLED
            if enabled:
                flags |= _ENABLED
            ref = split.reference(sync) if split.holds(sync) else None
            ran = enabled and ref is not None and ref[0] == y_d
            if ran and ref[3]:                # the drive ran this element of the trajectory
                flags |= _TRAJECTORY_ACTIVE
            if ran and self.closed and sync >= split.adapt_from:
                _, v_d, phi, _ = ref
                prev = self._split_prev
                dt = None if prev is None or sync - prev == 1 else (sync - prev) * self.period_s
                try:
                    self.controller.state, e, p = law.adapt(self.controller.state, y, y_d, v_d,
                                                            phi, dt)
                except Exception as err:  # noqa: BLE001 - as in _control
                    self.raise_fault(Fault.LAW_ERROR, t_s, f"the {self.law.name} law raised "
                                     f"{type(err).__name__}: {err}")
                    break
                self._split_prev = sync
            if enabled and abs(e) > e_max:
                self.raise_fault(Fault.TRACKING_ERROR, sync * self.period_s,
                                 f"|e| = {abs(e) * 1e6:.1f} µm is beyond "
                                 f"safety.tracking_error_max_m = {e_max * 1e6:g} µm")
            if dflags & _D_SATURATED:
                flags |= _SATURATED
                self.saturated_cycles += 1
            if self.faults and sync >= self._fault_from:   # the command in force had it
                flags |= _FAULT
            if sync > self._r_last:
                self._r_last = sync
                self.split_rows.append(m.TelemetrySample(
                    sync & 0xFFFF_FFFF, sync * self.period_s, y_d, y, e, s.u_v, p, F(flags)))
        self.lost_samples += split.reassembly.lost - lost_before

    def _split_start(self, n: int) -> int:
        """The SYNC a trajectory accepted at n starts at on a split drive: SILENCE_S after the
        newest SYNC the drive reported (after that silence it runs on by itself), and after
        every start given before, so that the drive's answer (``start``) names one trajectory."""
        start = max(n, self._drive_ran + 1, self._started + 1) \
            + math.ceil(SILENCE_S / self.period_s - 1e-9)
        self._started = start
        return start

    def _confirm_start(self, fb: m.DriveHorizonFeedback, samples, n: int) -> None:
        """A new trajectory (a Hold included) is begun on the drive once the drive's answer
        says it holds it (``start``). A drive that ran the trajectory's first SYNC with what
        came before (the command carrying it came after it: a slow cycle, a late frame)
        refuses it for good: it starts again later, after the newest SYNC the drive ran (made
        again from where what came before got to, for a Stop or a Hold), so the drive runs it
        from its start and no y_d jumps."""
        seg = self._unconfirmed
        if seg is None or seg is not self.segment:
            self._unconfirmed = None
            return
        if seg.start_n is None:
            return                            # not sampled yet: it begins at a later cycle
        if fb.start == seg.start_n:
            self._unconfirmed = None          # the drive holds it
        elif fb.sync >= seg.start_n \
                and cia402.state_of(fb.statusword) is DriveState.OPERATION_ENABLED:
            held = next((s.y_d_m for s in reversed(samples) if s.flags & DS.ENABLED), fb.y_m)
            first = seg.start_n
            seg.restart(self._split_start(n), hold_y_m=held)
            self._split.replan(seg, first, n, self.period_s)
            self.restarted_segments += 1
