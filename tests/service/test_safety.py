"""Safety of one axis, each case ending with zero output and the drive disabled: the CiA 402
walk, the feedback watchdog, soft stroke, saturation, NaN guards, rejections, e-stop."""
from __future__ import annotations

import math

import pytest

from arcdrive.protocol import codec, layouts
from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.enums import DriveState, EventKind, Fault, MessageType, Reason
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.protocol.header import HEADER, SCHEMA_VERSION
from arcdrive.service.law import Command
from arcdrive.twin import Stage

from loop_rig import config, samples, scripted_run
from arcdrive.protocol.can.cyclic import CW_LOCKSTEP

# these rigs run lockstep: every command carries the lockstep bit (protocol.can.cyclic)
LOCKSTEP_DISABLE = cia402.CW_DISABLE_VOLTAGE | CW_LOCKSTEP

SINE = m.Sinusoid(0.05, 4.0, 0.0, 1.0)
O = m.Origin(daemon_id=0, session_id=1)   # a network client of the rig's daemon (id 0)
S = DriveState


def events(items, kind=None):
    return [i.message for i in items if i.kind == "events"
            and (kind is None or i.message.kind is kind)]


def telemetry(items):
    return samples([i.message for i in items if i.kind == "telemetry"])


def assert_safe_end(drive):
    last = drive.sent[-1]
    assert last.u_v == 0.0 and last.controlword == LOCKSTEP_DISABLE
    assert drive.state is S.SWITCH_ON_DISABLED


def test_enable_walks_the_cia402_states_then_tracks_and_ends_disabled():
    slot, drive, items, _ = scripted_run(config(), Stage(), 2000, commands=[m.Enable(), SINE])
    walk = [s for i, s in enumerate(drive.states) if i == 0 or s is not drive.states[i - 1]]
    assert walk[:4] == [S.SWITCH_ON_DISABLED, S.READY_TO_SWITCH_ON, S.SWITCHED_ON,
                        S.OPERATION_ENABLED]
    active = telemetry(items)
    tracked = [s for s in active if s.flags & F.TRAJECTORY_ACTIVE]
    assert len(tracked) >= 1500 and max(abs(s.e_m) for s in tracked) < 20e-6
    assert_safe_end(drive)


def _nan_sinusoid_bytes(seq=7):
    payload = layouts.SINUSOID.pack(O.daemon_id, O.session_id, math.nan, 4.0, 0.0, 1.0)
    return HEADER.pack(MessageType.SINUSOID, SCHEMA_VERSION, len(payload), seq) + payload


def test_rejected_commands_get_a_reason_and_leave_the_run_untouched():
    clean_slot, _, clean, _ = scripted_run(config(), Stage(), 3000, commands=[m.Enable(), SINE])
    bad = {
        600: lambda intake, core: intake.on_bytes("x", "cmd_trajectory", _nan_sinusoid_bytes()),
        700: lambda intake, core: intake.on_bytes("x", "cmd_trajectory", codec.encode(
            m.Move(0.5, 0.1, 1.0, origin=O), 8)),                                   # beyond the stroke
        800: lambda intake, core: intake.on_bytes("x", "cmd_trajectory", codec.encode(
            m.Move(0.01, 50.0, 1.0, origin=O), 9)),                                 # v_max infeasible
        900: lambda intake, core: intake.on_bytes("x", "cmd_trajectory", codec.encode(
            m.Sinusoid(0.05, 150.0, 0.0, 1.0, O), 10)),                      # 7.5 m/s peak
        1000: lambda intake, core: intake.on_bytes("x", "cmd_trajectory", b"\x99garbage"),
        1100: lambda intake, core: intake.on_bytes("x", "cmd_control", codec.encode(SINE, 11)),
        1200: lambda intake, core: intake.submit("x", m.Move(math.nan, 0.1, 1.0), 12),
        1300: lambda intake, core: intake.on_bytes("x", "cmd_trajectory", codec.encode(
            m.Move(0.01, 0.1, 1.0, origin=O), 13)),                                 # busy: moving
    }
    slot, drive, items, intake = scripted_run(config(), Stage(), 3000, actions=bad,
                                              commands=[m.Enable(), SINE])
    rejected = events(items, EventKind.COMMAND_REJECTED)
    reasons = [(e.command_seq, e.reason) for e in rejected]
    assert reasons == [(7, Reason.MALFORMED), (8, Reason.OUT_OF_STROKE), (9, Reason.INFEASIBLE),
                       (10, Reason.INFEASIBLE), (0, Reason.MALFORMED),
                       (11, Reason.UNKNOWN_COMMAND), (12, Reason.MALFORMED), (13, Reason.BUSY)]
    assert all(e.text for e in rejected) and "nan" in rejected[0].text.lower()
    assert intake.malformed == 2
    a, b = telemetry(clean), telemetry(items)
    assert [(s.e_m, s.u_v) for s in a] == [(s.e_m, s.u_v) for s in b]
    assert not slot.core.faults


def test_feedback_watchdog_faults_on_the_3rd_silent_cycle_and_stays_until_cleared():
    actions = {
        1500: lambda intake, core: intake.submit("x", m.Enable(), 21),    # refused: faulted
        1800: lambda intake, core: intake.submit("x", m.ClearFault(), 22),
    }
    slot, drive, items, _ = scripted_run(config(), Stage(), 2400, actions=actions,
                                         dead=range(1000, 1700), commands=[m.Enable(), SINE])
    raised = events(items, EventKind.FAULT_RAISED)
    assert [e.faults for e in raised] == [Fault.FEEDBACK_WATCHDOG]
    first_missing = 1000 + 1                   # the cycle after the last answered command
    # the 3rd cycle without feedback, exactly (tests/core/test_axis_watchdog.py has the rest)
    assert raised[0].t_s == pytest.approx((first_missing + 2) * 0.4e-3, abs=1e-12)
    k_fault = round(raised[0].t_s / 0.4e-3)
    assert all(c.u_v == 0.0 for c in drive.sent[k_fault:])
    assert drive.sent[k_fault].controlword == LOCKSTEP_DISABLE
    refused = events(items, EventKind.COMMAND_REJECTED)
    assert [(e.command_seq, e.reason) for e in refused] == [(21, Reason.FAULT_ACTIVE)]
    # the refusal names the fault and the command that clears it, not a Python repr
    assert "FEEDBACK_WATCHDOG" in refused[0].text and "<Fault" not in refused[0].text
    assert "arcdrive control clear-fault" in refused[0].text
    assert events(items, EventKind.FAULT_CLEARED)
    # cleared: back to disabled, never straight to motion
    assert slot.core.state is S.SWITCH_ON_DISABLED and slot.core.target is S.SWITCH_ON_DISABLED
    assert S.OPERATION_ENABLED not in drive.states[k_fault:]
    assert_safe_end(drive)


def test_saturation_clips_u_and_flags_it():
    slot, drive, items, _ = scripted_run(config(safety={"u_limit_v": 0.05}), Stage(), 1500,
                                         commands=[m.Enable(), SINE])
    tel = telemetry(items)
    assert max(abs(s.u_v) for s in tel) <= 0.05
    assert max(abs(c.u_v) for c in drive.sent) <= 0.05
    flagged = sum(1 for s in tel if s.flags & F.SATURATED)
    assert flagged > 0 and flagged == slot.core.saturated_cycles
    assert_safe_end(drive)


def test_position_outside_the_soft_stroke_faults_and_holds_zero():
    slot, drive, items, _ = scripted_run(config(), Stage(x0_m=0.195), 50, commands=[m.Enable()])
    assert [e.faults for e in events(items, EventKind.FAULT_RAISED)] == [Fault.STROKE_LIMIT]
    assert all(c.u_v == 0.0 for c in drive.sent)
    assert S.OPERATION_ENABLED not in drive.states
    assert_safe_end(drive)


def test_emergency_stop_mid_move_zeroes_the_output_and_disables():
    stop = {1000: lambda intake, core: intake.submit("x", m.EmergencyStop(), 31)}
    move = m.Move(0.05, 0.1, 1.0, 0.0)
    slot, drive, items, _ = scripted_run(config(), Stage(), 1200, actions=stop,
                                         commands=[m.Enable(), move])
    assert any(abs(c.u_v) > 0 for c in drive.sent[:1000])
    k = 1001                                    # applied in the cycle after its submission
    assert all(c.u_v == 0.0 for c in drive.sent[k:])
    assert drive.sent[k].controlword == LOCKSTEP_DISABLE
    assert drive.states[k] is S.SWITCH_ON_DISABLED
    assert slot.core.faults == Fault.EMERGENCY_STOP


def test_a_non_finite_law_output_is_caught_before_the_drive():
    def poison(intake, core):
        core.controller.step = lambda y, ref, dt_s=None: Command(math.nan, 0.0, 0.0, 0.0, 0.0)

    slot, drive, items, _ = scripted_run(config(), Stage(), 400, actions={300: poison},
                                         commands=[m.Enable(), SINE])
    assert [e.faults for e in events(items, EventKind.FAULT_RAISED)] == [Fault.NON_FINITE_INPUT]
    assert all(math.isfinite(c.u_v) for c in drive.sent)
    assert all(c.u_v == 0.0 for c in drive.sent[301:])
    assert_safe_end(drive)


def test_exception_path_sends_disable(monkeypatch):
    from loop_rig import ScriptedDrive

    sent = []
    orig = ScriptedDrive.send

    def send(self, command):
        sent.append(command)
        if len(sent) == 200:
            raise RuntimeError("link broke")
        orig(self, command)

    monkeypatch.setattr(ScriptedDrive, "send", send)
    with pytest.raises(RuntimeError, match="link broke"):    # the loop re-raises after its safe stop
        scripted_run(config(), Stage(), 400, commands=[m.Enable()])
    assert len(sent) == 201
    assert sent[-1].u_v == 0.0 and sent[-1].controlword == cia402.CW_DISABLE_VOLTAGE  # exit path


def test_a_move_reaches_its_target():
    move = m.Move(0.02, 0.1, 1.0, 0.2)
    slot, drive, items, _ = scripted_run(config(), Stage(), 2500, commands=[m.Enable(), move])
    tel = telemetry(items)
    rest = [s for s in tel if s.flags & F.ENABLED and not s.flags & F.TRAJECTORY_ACTIVE
            and s.y_d_m == 0.02]
    assert rest and abs(rest[-1].y_m - 0.02) < 5e-6
