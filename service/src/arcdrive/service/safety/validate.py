"""Checks a command must pass before it is accepted, each refusal a CommandRejected whose
``reason`` is a protocol Reason name. Stateless: what the current state allows is decided in
the loop (``arcdrive.service.loop.axis``)."""
from __future__ import annotations

import math

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import Reason
from arcdrive.protocol.errors import CommandRejected
from arcdrive.service.config import SafetyConfig

TRAJECTORY_COMMANDS = (m.Sinusoid, m.Move, m.MoveSequence, m.Hold, m.Stop)
CONTROLLER_COMMANDS = (m.Enable, m.Disable, m.SelectLaw, m.ResetEstimates, m.ClearFault,
                       m.EmergencyStop, m.LawExtensions)


def reject(reason: Reason, text: str) -> CommandRejected:
    return CommandRejected(text, reason=reason.name)


def reason_of(err: CommandRejected) -> Reason:
    return Reason.__members__.get(err.reason, Reason.INTERNAL)


def _finite(msg: object, *names: str) -> None:
    for name in names:
        v = getattr(msg, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise reject(Reason.MALFORMED, f"{type(msg).__name__}.{name} = {v!r}; a finite number "
                                           "is required")


def _in_stroke(lo: float, hi: float, s: SafetyConfig, what: str) -> None:
    if lo < s.stroke_min_m or hi > s.stroke_max_m:
        raise reject(Reason.OUT_OF_STROKE,
                     f"{what} spans [{lo:.6g}, {hi:.6g}] m, beyond the soft stroke "
                     f"[{s.stroke_min_m:.6g}, {s.stroke_max_m:.6g}] m")


def _move(mv: m.Move, s: SafetyConfig, what: str) -> None:
    _finite(mv, "target_m", "v_max_m_s", "a_max_m_s2", "dwell_s")
    _in_stroke(mv.target_m, mv.target_m, s, f"{what} target")
    if not 0 < mv.v_max_m_s <= s.v_max_m_s:
        raise reject(Reason.INFEASIBLE, f"{what} v_max_m_s = {mv.v_max_m_s!r}; accepted: "
                                        f"(0, {s.v_max_m_s}] m/s")
    if not 0 < mv.a_max_m_s2 <= s.a_max_m_s2:
        raise reject(Reason.INFEASIBLE, f"{what} a_max_m_s2 = {mv.a_max_m_s2!r}; accepted: "
                                        f"(0, {s.a_max_m_s2}] m/s²")
    if mv.dwell_s < 0:
        raise reject(Reason.INFEASIBLE, f"{what} dwell_s = {mv.dwell_s!r}; a dwell ≥ 0 is required")


def validate(msg: object, s: SafetyConfig) -> None:
    """Raise CommandRejected unless ``msg`` is a command that the axis could accept."""
    if isinstance(msg, m.Sinusoid):
        _finite(msg, "amplitude_m", "omega_rad_s", "offset_m", "duration_s")
        if msg.amplitude_m < 0 or msg.duration_s <= 0 or msg.omega_rad_s <= 0:
            raise reject(Reason.INFEASIBLE, "Sinusoid needs amplitude_m ≥ 0, omega_rad_s > 0 and "
                                            "duration_s > 0")
        _in_stroke(msg.offset_m - msg.amplitude_m, msg.offset_m + msg.amplitude_m, s, "Sinusoid")
        if msg.omega_rad_s > s.omega_max_rad_s:
            raise reject(Reason.INFEASIBLE, f"Sinusoid omega_rad_s = {msg.omega_rad_s!r}; accepted: "
                                            f"(0, {s.omega_max_rad_s}] rad/s")
        v, a = msg.amplitude_m * msg.omega_rad_s, msg.amplitude_m * msg.omega_rad_s ** 2
        if v > s.v_max_m_s or a > s.a_max_m_s2:
            raise reject(Reason.INFEASIBLE, f"Sinusoid peaks at {v:.4g} m/s, {a:.4g} m/s²; the axis "
                                            f"accepts {s.v_max_m_s} m/s, {s.a_max_m_s2} m/s²")
    elif isinstance(msg, m.Move):
        _move(msg, s, "Move")
    elif isinstance(msg, m.MoveSequence):
        if not msg.moves:
            raise reject(Reason.MALFORMED, "MoveSequence holds no moves; 1 … 64 are accepted")
        for i, mv in enumerate(msg.moves):
            _move(mv, s, f"MoveSequence moves[{i}]")
    elif not isinstance(msg, TRAJECTORY_COMMANDS + CONTROLLER_COMMANDS):
        raise reject(Reason.UNKNOWN_COMMAND, f"{type(msg).__name__} is not a command an axis accepts")
