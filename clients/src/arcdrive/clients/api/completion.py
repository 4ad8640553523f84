"""When a commanded trajectory is done, decided from telemetry alone (sans-IO).

The protocol has no "trajectory finished" event: the loop sets ``SampleFlags.TRAJECTORY_ACTIVE``
while a trajectory runs and ``ENABLED`` while the drive is in OPERATION_ENABLED with force
applied. A move is complete only when it ran to its end enabled: after the command was
accepted, ENABLED samples show the flag set and then clear, and one more ENABLED sample
confirms it (in the synchronous cycle a row's ENABLED belongs to the previous command, so the
row where a safe stop begins can look like an end; the next row, disabled, tells them apart).
If the flag is never seen set (a move of zero length), ENABLED samples past the trajectory's
own nominal duration complete it.

Anything else ends the wait as what it is: a sample flagged FAULT is a fault (``faulted``),
whether or not the FAULT_RAISED event has arrived yet; a sample without ENABLED once the axis
was enabled, or no ENABLED sample within ``ENABLE_WITHIN_S`` of loop time, is an abort
(``aborted`` says which).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from arcdrive.protocol.enums import SampleFlags
from arcdrive.protocol.messages import Hold, Move, MoveSequence, Sinusoid, Stop, TelemetrySample

Trajectory = Sinusoid | Move | MoveSequence | Hold | Stop
ENABLE_WITHIN_S = 1.0  # loop time after acceptance within which the axis must show ENABLED


def p2p_duration_s(distance_m: float, v_max_m_s: float, a_max_m_s2: float) -> float:
    """Nominal time of a rest-to-rest trapezoidal (or triangular) velocity profile."""
    d = abs(distance_m)
    if d == 0.0:
        return 0.0
    if d >= v_max_m_s ** 2 / a_max_m_s2:  # reaches v_max: accelerate, cruise, decelerate
        return d / v_max_m_s + v_max_m_s / a_max_m_s2
    return 2.0 * math.sqrt(d / a_max_m_s2)  # triangle: never reaches v_max


def nominal_duration_s(command: Trajectory, y_d_start_m: float | None) -> float:
    """How long the trajectory should take; the start is unknown before any telemetry (then 0)."""
    if isinstance(command, Sinusoid):
        return command.duration_s
    moves = (command,) if isinstance(command, Move) else getattr(command, "moves", ())
    total, y = 0.0, y_d_start_m
    for move in moves:
        if y is not None:
            total += p2p_duration_s(move.target_m - y, move.v_max_m_s, move.a_max_m_s2)
        total += move.dwell_s
        y = move.target_m
    return total


@dataclass(frozen=True, slots=True)
class MoveReport:
    """What a finished (or abandoned) trajectory did, from the telemetry samples after acceptance."""

    completed: bool  # the trajectory ended by itself (False: superseded by another command)
    duration_s: float  # loop time from the first sample after acceptance to the last one
    samples: int  # telemetry samples observed after acceptance
    final_y_m: float  # measured position at the end
    final_y_d_m: float  # desired position at the end
    final_e_m: float  # tracking error e = y - y_d (Xu & Yao 2000, eq. 11) at the end
    max_abs_e_m: float  # max |e| while the trajectory ran
    telemetry_pauses: int = 0  # times no telemetry came for the stale time and Status was asked


class CompletionTracker:
    """Feed it samples after acceptance; ``done`` turns True once the trajectory has ended:
    completed, ``faulted``, or ``aborted`` (a text saying how)."""

    def __init__(self, command: Trajectory, y_d_start_m: float | None = None) -> None:
        """``y_d_start_m``: y_d when the command was accepted; None takes the first sample's."""
        self._command = command
        self.expected_s = None if y_d_start_m is None else nominal_duration_s(command, y_d_start_m)
        self._t0: float | None = None
        self._seen_active = False
        self._seen_enabled = False
        self._ending = False                  # an ENABLED sample past the end, to be confirmed
        self._last: TelemetrySample | None = None
        self._max_abs_e = 0.0
        self._n = 0
        self.done = False
        self.faulted = False
        self.aborted: str | None = None

    def feed(self, sample: TelemetrySample) -> bool:
        """Take one sample (in time order); returns ``done``."""
        if self.done:
            return True
        if self._t0 is None:
            self._t0 = sample.t_s
            if self.expected_s is None:
                self.expected_s = nominal_duration_s(self._command, sample.y_d_m)
        self._n += 1
        self._last = sample
        elapsed_s = sample.t_s - self._t0
        if sample.flags & SampleFlags.FAULT:
            self.faulted = self.done = True
        elif not sample.flags & SampleFlags.ENABLED:
            if self._seen_enabled:
                self.aborted = (f"the axis left OPERATION_ENABLED at t = {sample.t_s:.4f} s, "
                                "before the trajectory's end")
            elif elapsed_s >= ENABLE_WITHIN_S:
                self.aborted = (f"the axis did not reach OPERATION_ENABLED within "
                                f"{ENABLE_WITHIN_S:g} s of loop time: the trajectory never ran")
            self.done = self.aborted is not None
        else:
            self._seen_enabled = True
            self._max_abs_e = max(self._max_abs_e, abs(sample.e_m))
            if sample.flags & SampleFlags.TRAJECTORY_ACTIVE:
                self._seen_active, self._ending = True, False
            elif self._seen_active or elapsed_s >= self.expected_s:
                self.done, self._ending = self._ending, True
        return self.done

    def report(self, completed: bool = True) -> MoveReport:
        last = self._last
        if last is None:
            nan = math.nan
            return MoveReport(completed, 0.0, 0, nan, nan, nan, nan)
        assert self._t0 is not None
        return MoveReport(completed, last.t_s - self._t0, self._n, last.y_m, last.y_d_m,
                          last.e_m, self._max_abs_e)
