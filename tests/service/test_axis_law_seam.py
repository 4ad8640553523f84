"""What ``AxisCore`` asks of its law and what it does with the answer, to the cycle, from
hand-built rows: the position and grid time of each step and the time since the previous one,
resets, the NaN guard, the following-error window and saturation at their bounds (event text
whole), the configured gains and sample period, law extensions while disabled, holding or
moving, and the estimates. Sans-IO; a stand-in law where the core's side is what is checked."""
from __future__ import annotations

import dataclasses
import math

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.enums import ControlLaw, EventKind, Fault, MessageType, Reason
from arcdrive.protocol.enums import SampleFlags as F
from arcdrive.protocol.errors import ConfigError
from arcdrive.service.law import Command, Pid, PidConfig
from arcdrive.service.law.dcarc import GAMMA_DCARC1, GAMMA_DCARC2, THETA0, THETA_MAX, THETA_MIN
from arcdrive.service.law.regressor import PAPER_HARMONICS, parameter_names
from arcdrive.service.loop.axis import AxisCore

from axis_hand import EN, S, T, Hand, StubLaw, enabled, make, row

OK = F.ENABLED
RIPPLE = (m.BasisSpec(EffectKind.POSITION_PERIODIC, Term.SIN, 0.0133, 0.004, -0.03, 0.03, 500.0),
          m.BasisSpec(EffectKind.POSITION_PERIODIC, Term.COS, 0.0133, -0.002, -0.03, 0.03, 500.0))
BUSY_TEXT = ("a trajectory is running; law extensions are accepted while the axis is disabled "
             "or holding (send Hold or wait for its end)")


def accepted(n, command, seq):
    return m.Event(n * T, EventKind.COMMAND_ACCEPTED, command=command, command_seq=seq)


def answers(*commands):
    """A stand-in law answering each step with the next (u, e, p)."""
    it = iter(commands)
    return StubLaw(answer=lambda y, ref: Command(*next(it), 0.0, 0.0))


def test_reset_estimates_restarts_the_law_at_the_measured_position_or_at_zero_before_any():
    law = StubLaw()
    hand = Hand(make())
    hand.core.controller = law
    hand.cycle(None, commands=[(m.ResetEstimates(), 1)])
    hand.cycle(S.SWITCH_ON_DISABLED, 12, [(m.ResetEstimates(), 2)])
    assert law.resets == [0.0, row(0, y_um=12).y_m]
    assert isinstance(law.resets[0], float)
    assert hand.events() == {0: [accepted(0, MessageType.RESET_ESTIMATES, 1)],
                             1: [accepted(1, MessageType.RESET_ESTIMATES, 2)]}


def test_re_enabling_on_a_silent_cycle_closes_on_the_last_position_and_a_row_then_due_is_one_step():
    """Synchronous: Disable at 4; cycle 6 has no answer but the drive reported enabled at 5,
    so Enable closes the loop at once, on y of SYNC 4 at grid index 5 (n - 1); the row of
    SYNC 5 then comes at 7, one grid step after nothing: dt is one T_s (None), not 0."""
    law = StubLaw()
    hand = enabled(make(False), y_um=10, law=law)           # closed at 3, on grid index 2
    hand.cycle(EN, 30, [(m.Disable(), 2)])                  # cycle 4: row of SYNC 3
    hand.cycle(EN, 40)                                      # cycle 5: still enabled
    hand.cycle(None, commands=[(m.Enable(), 3)])            # cycle 6
    hand.cycle(EN, 50, fb=row(5, EN, 50))                   # cycle 7: row of SYNC 5, grid 5
    y10, y40, y50 = (row(0, y_um=v).y_m for v in (10, 40, 50))
    assert law.resets == [y10, y40]
    assert [(s[0], s[1].t_s, s[1].y_m, s[2]) for s in law.steps] == [
        (y10, 2 * T, y10, None), (y40, 5 * T, y40, None), (y50, 5 * T, y40, None)]
    assert [c.u_v for c in hand.sent[3:]] == [0.25, 0.0, 0.0, 0.25, 0.25]
    assert hand.sent[6].controlword == cia402.CW_ENABLE_OPERATION


def test_missed_cycles_hold_the_command_and_the_next_step_spans_them():
    law = StubLaw(us=[0.1, 0.2, 0.3])
    hand = enabled(make(), law=law)
    hand.cycle(EN, 1)                                       # cycle 4
    hand.cycle(None)
    hand.cycle(None)
    hand.cycle(EN, 2)                                       # cycle 7: 3 grid steps after 4
    assert [s[2] for s in law.steps] == [None, None, 3 * T]
    assert [s[1].t_s for s in law.steps] == [3 * T, 4 * T, 7 * T]
    assert [c.u_v for c in hand.sent[3:]] == [0.1, 0.2, 0.2, 0.2, 0.3]


@pytest.mark.parametrize("u, e, p, shown", [(math.nan, 0.0, 0.0, "nan"), (0.25, math.inf, 0.0, "0.25"),
                                            (0.25, 0.0, -math.inf, "0.25")])
def test_a_non_finite_answer_of_the_law_faults_at_its_cycle_before_any_force(u, e, p, shown):
    hand = enabled(make(), law=answers((0.1, 0.0, 0.0), (u, e, p)))
    hand.cycle(EN, 0)                                       # cycle 4
    hand.cycle(EN, 0)
    assert hand.events()[4] == [m.Event(4 * T, EventKind.FAULT_RAISED, faults=Fault.NON_FINITE_INPUT,
                                        text=f"the law returned u = {shown}")]
    assert [(c.u_v, c.controlword) for c in hand.sent[3:]] == [
        (0.1, cia402.CW_ENABLE_OPERATION | hand.mode)] + [(0.0, cia402.CW_DISABLE_VOLTAGE | hand.mode)] * 2
    assert hand.rows[4].flags == F.FAULT and hand.rows[4].u_v == 0.0


def test_the_following_error_window_includes_its_bound_and_faults_beyond_it_in_micrometres():
    hand = enabled(make(safety={"tracking_error_max_m": 2e-6}),
                   law=answers((0.1, 2e-6, 0.0), (0.1, -2e-6, 0.0), (0.1, -3e-6, 0.0)))
    hand.cycle(EN, 0)
    hand.cycle(EN, 0)                                       # cycle 5
    hand.cycle(EN, 0)
    assert hand.events() == {
        0: [accepted(0, MessageType.ENABLE, 1)],
        5: [m.Event(5 * T, EventKind.FAULT_RAISED, faults=Fault.TRACKING_ERROR,
                    text="|e| = 3.0 µm is beyond safety.tracking_error_max_m = 2 µm")]}
    assert [c.u_v for c in hand.sent[3:]] == [0.1, 0.1, 0.0, 0.0]
    assert [r.flags for r in hand.rows[3:]] == [OK, OK, F.FAULT, F.FAULT]


def test_the_following_error_text_gives_micrometres_to_every_digit_shown():
    hand = enabled(make(safety={"tracking_error_max_m": 0.9}), law=answers((0.1, 0.0, 0.0), (0.1, 0.95, 0.0)))
    hand.cycle(EN, 0)
    assert hand.events()[4] == [m.Event(4 * T, EventKind.FAULT_RAISED, faults=Fault.TRACKING_ERROR,
                                        text="|e| = 950000.0 µm is beyond "
                                             "safety.tracking_error_max_m = 900000 µm")]


def test_saturation_clips_beyond_the_limit_on_either_side_and_not_at_it():
    hand = enabled(make(safety={"u_limit_v": 0.5}), law=StubLaw(us=[0.5, -0.7, 0.7, -0.5]))
    for _ in range(3):
        hand.cycle(EN, 0)
    assert [c.u_v for c in hand.sent[3:]] == [0.5, -0.5, 0.5, -0.5]
    assert [r.flags for r in hand.rows[3:]] == [OK, OK | F.SATURATED, OK | F.SATURATED, OK]
    assert [r.u_v for r in hand.rows[3:]] == [0.5, -0.5, 0.5, -0.5]
    assert hand.core.saturated_cycles == 2


def test_the_configured_gains_and_sample_period_go_to_the_configured_law_only():
    core = make(period_s=1e-3, law={"name": "DCARC1", "k1_per_s": 300.0})
    cfg = core.controller.law.config
    assert (cfg.k1_per_s, cfg.gamma, cfg.sample_period_s) == (300.0, GAMMA_DCARC1, 1e-3)
    hand = Hand(core)
    hand.cycle(S.SWITCH_ON_DISABLED, 0, [(m.SelectLaw(ControlLaw.DCARC2), 1)])
    cfg = core.controller.law.config
    assert (cfg.k1_per_s, cfg.gamma, cfg.sample_period_s) == (400.0, GAMMA_DCARC2, 1e-3)
    hand.cycle(S.SWITCH_ON_DISABLED, 0, [(m.SelectLaw(ControlLaw.PID), 2)])
    assert isinstance(core.controller.law, Pid)
    assert core.controller.law.config == PidConfig(sample_period_s=1e-3)
    hand.cycle(S.SWITCH_ON_DISABLED, 0, [(m.SelectLaw(ControlLaw.DCARC1), 3)])
    assert core.controller.law.config.k1_per_s == 300.0
    assert [e.kind for e in core.events] == [EventKind.COMMAND_ACCEPTED] * 3


def test_a_configured_pid_keeps_its_gains_and_an_adaptive_law_selected_after_gets_none():
    core = make(law={"name": "PID", "k_p_v_per_m": 1000.0})
    assert core.controller.law.config == PidConfig(k_p_v_per_m=1000.0)
    core.apply(m.SelectLaw(ControlLaw.DCARC1), 1, 0.0, 0)
    assert core.controller.law.config.k1_per_s == 400.0 and core.estimates(0.0) is not None


def test_an_axis_config_built_in_code_with_a_bad_gain_is_refused_naming_its_key():
    cfg = dataclasses.replace(make().cfg, law_gains={"k9": 1.0})
    with pytest.raises(ConfigError) as err:
        AxisCore(cfg, T)
    assert str(err.value) == ("axes.x.law.k9 is not a gain of this law; accepted: k1_per_s, robust, "
                              "theta_min, theta_max, theta0, gamma, pitch_m, harmonics")


def test_the_estimates_name_theta_with_units_and_bounds_at_the_given_time():
    core = make()
    expected = m.Estimates(0.25, tuple(m.ThetaEntry(n, u, v, lo, hi) for (n, u), v, lo, hi
                                       in zip(parameter_names(PAPER_HARMONICS), THETA0, THETA_MIN, THETA_MAX)))
    assert core.estimates(0.25) == expected
    assert make(law="PID").estimates(0.25) is None


# ---- law extensions ----------------------------------------------------------------------

def test_extensions_while_disabled_build_the_law_anew_and_are_told_and_kept():
    told = []
    core = AxisCore(make().cfg, T, lockstep=True, on_extensions=told.append)
    hand = Hand(core)
    hand.cycle(S.SWITCH_ON_DISABLED, 0, [(m.LawExtensions(RIPPLE), 4)])
    assert hand.ev(0) == [accepted(0, MessageType.LAW_EXTENSIONS, 4)]
    assert told == [RIPPLE] and core.extensions == RIPPLE
    params = core.controller.parameters()
    assert [(p.name, p.value) for p in params[10:]] == [("x1_pp_s", 0.004), ("x2_pp_c", -0.002)]
    assert tuple(p.value for p in params[:10]) == THETA0


def test_extensions_given_at_start_are_a_tuple_and_a_pid_keeps_them_for_the_next_adaptive_law():
    core = AxisCore(make().cfg, T, extensions=list(RIPPLE))
    assert core.extensions == RIPPLE and len(core.controller.parameters()) == 12
    pid = AxisCore(make(law="PID").cfg, T, extensions=RIPPLE)
    assert isinstance(pid.controller.law, Pid) and pid.extensions == RIPPLE
    pid.apply(m.SelectLaw(ControlLaw.DCARC2), 1, 0.0, 0)
    assert [p.name for p in pid.controller.parameters()][10:] == ["x1_pp_s", "x2_pp_c"]


def test_extensions_on_a_pid_are_refused_as_unsupported_naming_what_to_select():
    told = []
    core = AxisCore(make(law="PID").cfg, T, on_extensions=told.append)
    core.apply(m.LawExtensions(RIPPLE), 6, 2 * T, 2)
    assert core.events == [m.Event(2 * T, EventKind.COMMAND_REJECTED, reason=Reason.UNSUPPORTED,
                                   command=MessageType.LAW_EXTENSIONS, command_seq=6,
                                   text="law PID takes no law extensions; select DCARC1 or DCARC2 first")]
    assert told == [] and core.extensions == ()


def test_extensions_while_holding_keep_the_adapted_theta():
    """Real DCARC1: closed at y = 0, then 3 µm off for 5 cycles so θ̂ moves; extensions then
    keep those θ̂ (the law is extended, not rebuilt) and start theirs at theta0."""
    hand = enabled(make())
    for _ in range(5):
        hand.cycle(EN, 3)
    before = hand.core.controller.theta
    assert before != THETA0
    hand.cycle(EN, 3, [(m.LawExtensions(RIPPLE), 9)])     # cycle 9
    assert hand.ev(9) == [accepted(9, MessageType.LAW_EXTENSIONS, 9)]
    # extended() restarts eq. (31)'s integral (no previous e), so cycle 9 adapts nothing
    assert hand.core.controller.theta == before + (0.004, -0.002)


def test_extensions_mid_trajectory_are_busy_and_accepted_once_it_has_ended():
    hand = enabled(make())
    move = m.Move(0.0004, 0.1, 1.0, 0.0)                 # 0.04 s: 100 cycles from cycle 4
    hand.cycle(EN, 0, [(move, 1)])
    for _ in range(50):
        hand.cycle(EN, 0)
    hand.cycle(EN, 0, [(m.LawExtensions(RIPPLE), 2)])    # cycle 55
    assert hand.ev(55) == [m.Event(55 * T, EventKind.COMMAND_REJECTED, reason=Reason.BUSY,
                                   command=MessageType.LAW_EXTENSIONS, command_seq=2, text=BUSY_TEXT)]
    while hand.n < 104:
        hand.cycle(EN, 0)
    hand.cycle(EN, 0, [(m.LawExtensions(RIPPLE), 3)])    # cycle 104: the move has ended
    assert hand.ev(104) == [accepted(104, MessageType.LAW_EXTENSIONS, 3)]
    assert hand.core.extensions == RIPPLE


def test_extensions_before_the_loop_closes_are_accepted_though_a_trajectory_waits():
    hand = Hand(make())
    hand.cycle(S.SWITCH_ON_DISABLED, 0, [(m.Enable(), 1)])
    hand.cycle(S.READY_TO_SWITCH_ON, 0, [(m.Move(0.0004, 0.1, 1.0, 0.0), 2),
                                         (m.LawExtensions(RIPPLE), 3)])
    assert hand.ev(1) == [accepted(1, MessageType.MOVE, 2), accepted(1, MessageType.LAW_EXTENSIONS, 3)]
    assert hand.core.extensions == RIPPLE and len(hand.core.controller.theta) == 12
