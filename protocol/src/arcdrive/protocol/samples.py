"""One representative instance of every message, for benchmarks, examples and smoke tests."""
import math

from arcdrive.protocol import messages as m
from arcdrive.protocol.enums import (
    ControlLaw, DriveSampleFlags, DriveState, EventKind, Fault, MessageType, QueryTopic, Reason, SampleFlags,
)
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.limits import TELEMETRY_N_DEFAULT


def telemetry(n: int = TELEMETRY_N_DEFAULT, period_s: float = 1 / 2500, cycle0: int = 0) -> m.Telemetry:
    """n samples of a 10 mm, 1 Hz sinusoid tracked with a small error."""
    samples = []
    for k in range(n):
        t = (cycle0 + k) * period_s
        y_d = 0.01 * math.sin(2 * math.pi * t)
        e = 2e-6 * math.cos(2 * math.pi * t)
        samples.append(m.TelemetrySample(cycle0 + k, t, y_d, y_d + e, e, 0.1 * math.cos(t),
                                         50 * e, SampleFlags.ENABLED | SampleFlags.TRAJECTORY_ACTIVE))
    return m.Telemetry(tuple(samples))


def estimates() -> m.Estimates:
    return m.Estimates(1.5, tuple(m.ThetaEntry(name, unit, 0.5, -1.0, 2.0)
                                  for name, unit in m.PAPER_THETA))


ORIGIN = m.Origin(daemon_id=0x0123_4567_89AB_CDEF, session_id=0xFEDC_BA98_7654_3210)


def law_extensions() -> m.LawExtensions:
    """A 13.3 mm position ripple (sin, cos) and a viscous direction asymmetry."""
    return m.LawExtensions((
        m.BasisSpec(EffectKind.POSITION_PERIODIC, Term.SIN, 0.0133, 0.01, -0.03, 0.03, 500.0),
        m.BasisSpec(EffectKind.POSITION_PERIODIC, Term.COS, 0.0133, -0.004, -0.03, 0.03, 500.0),
        m.BasisSpec(EffectKind.FRICTION_ASYMMETRY, Term.ABS_VELOCITY, 0.0, 0.02, -0.1, 0.1, 10.0),
    ), ORIGIN)


def all_messages() -> dict[str, m.Message]:
    move = m.Move(0.02, 0.1, 1.0, 0.25, ORIGIN)
    return {
        "Sinusoid": m.Sinusoid(0.01, 2 * math.pi, 0.0, 10.0, ORIGIN),
        "Move": move,
        "MoveSequence": m.MoveSequence((m.Move(0.02, 0.1, 1.0, 0.25), m.Move(-0.02, 0.2, 2.0),
                                        m.Move(0.0, 0.1, 1.0)), ORIGIN),
        "Hold": m.Hold(ORIGIN),
        "Stop": m.Stop(ORIGIN),
        "Enable": m.Enable(ORIGIN),
        "Disable": m.Disable(ORIGIN),
        "SelectLaw": m.SelectLaw(ControlLaw.DCARC2, ORIGIN),
        "ResetEstimates": m.ResetEstimates(ORIGIN),
        "ClearFault": m.ClearFault(ORIGIN),
        "EmergencyStop": m.EmergencyStop(ORIGIN),
        "Telemetry": telemetry(),
        "Estimates": estimates(),
        "Status": m.Status(12.5, DriveState.OPERATION_ENABLED, Fault.NONE, ControlLaw.DCARC1,
                           m.LoopStats(0.0004, 1.2e-5, 1, 0, 31250), 0x0123_4567_89AB_CDEF),
        "Heartbeat": m.Heartbeat(12.5, DriveState.OPERATION_ENABLED, Fault.NONE),
        "DriveCommand": m.DriveCommand(1234, 0x000F, 0.104321),
        "DriveFeedback": m.DriveFeedback(1234, 0x0237, 10_250),
        "DriveHorizon": m.DriveHorizon(
            1234, 0x000F, 1234, 1233, 1200,
            m.HorizonGains(400.0, 20.0, 30.0, 10.0, 0.02, 2e5, 40.0, 10.0, 0.4e-3, -0.19, 0.19,
                           5.0, 50.0),
            tuple(m.HorizonElement(0.01 + 1e-5 * k, 0.025, 0.125, 1.5, 2300.0) for k in range(3))),
        "DriveHorizonFeedback": m.DriveHorizonFeedback(
            1234, 0x0237, 10_250, 1234, 49, 1200, Fault.NONE,
            (m.DriveSample(1233, 10_240, 0.01024, 0.25, DriveSampleFlags.ENABLED),
             m.DriveSample(1234, 10_250, 0.01025, 0.5, DriveSampleFlags.ENABLED))),
        "Event": m.Event(3.0, EventKind.COMMAND_REJECTED, Reason.OUT_OF_STROKE,
                         command=MessageType.MOVE, command_seq=17,
                         text="target 0.3 m outside stroke [-0.05, 0.05] m"),
        "Query": m.Query(QueryTopic.STATUS, 0xFEDC_BA98_7654_3210),
        "ConfigReply": m.ConfigReply((m.ConfigEntry("stroke.max_m", 0.05, "m"),
                                      m.ConfigEntry("loop.period_s", 0.0004, "s"))),
        "ErrorReply": m.ErrorReply(Reason.UNSUPPORTED, MessageType.QUERY, 9, "no such topic"),
        "LawExtensions": law_extensions(),
    }
