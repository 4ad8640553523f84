"""Law extensions on one axis (sans-IO): accepted while disabled or holding, refused with a
typed reason mid-trajectory or on a PID, carried into θ̂ and the estimates, persisted; and the
law seam: gains from [axes.<n>.law], the registry by ControlLaw."""
from __future__ import annotations

import pytest

from arcdrive.protocol import messages as m
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.enums import ControlLaw, EventKind, MessageType, Reason
from arcdrive.protocol.errors import ConfigError
from arcdrive.service.config import load_config
from arcdrive.service.daemon.extensions import ExtensionStore
from arcdrive.service.law import LAWS, gain_keys, make_law
from arcdrive.service.loop.axis import AxisCore
from arcdrive.twin import Stage

from loop_rig import config, scripted_run

RIPPLE = (m.BasisSpec(EffectKind.POSITION_PERIODIC, Term.SIN, 0.0133, 0.004, -0.03, 0.03, 500.0),
          m.BasisSpec(EffectKind.POSITION_PERIODIC, Term.COS, 0.0133, -0.002, -0.03, 0.03, 500.0))
SINE = m.Sinusoid(0.05, 4.0, 0.0, 0.6)


def answers(items, command=MessageType.LAW_EXTENSIONS):
    return [i.message for i in items if i.kind == "events" and i.message.command is command]


def test_accepted_while_disabled_then_in_the_estimates_and_told_to_the_store():
    told = []
    cfg = config()
    slot, drive, items, intake = scripted_run(
        cfg, Stage(), 200, commands=[m.LawExtensions(RIPPLE), m.Enable()])
    (ev,) = answers(items)
    assert ev.kind is EventKind.COMMAND_ACCEPTED
    est = slot.core.estimates(0.0)
    names = [e.name for e in est.theta]
    assert names[10:] == ["x1_pp_s", "x2_pp_c"] and len(names) == 12
    assert [e.min for e in est.theta[10:]] == [-0.03, -0.03]
    core = AxisCore(cfg.axes[0], cfg.loop.period_s, on_extensions=told.append)
    core.apply(m.LawExtensions(RIPPLE), 1, 0.0, 0)
    assert told == [RIPPLE] and core.extensions == RIPPLE


def test_refused_busy_mid_trajectory_accepted_once_holding_with_theta_carried():
    def augment(intake, core):
        intake.submit("x", m.LawExtensions(RIPPLE), seq=7)
    cfg = config()
    # cycle 800: the 0.6 s sinusoid (1500 cycles) is running; cycle 2600: it has ended
    slot, drive, items, _ = scripted_run(cfg, Stage(), 2700, commands=[m.Enable(), SINE],
                                         actions={800: augment, 2600: augment})
    first, second = answers(items)
    assert first.kind is EventKind.COMMAND_REJECTED and first.reason is Reason.BUSY
    assert "holding" in first.text
    assert second.kind is EventKind.COMMAND_ACCEPTED
    theta = slot.core.controller.theta
    assert len(theta) == 12
    assert theta[:10] != make_law("DCARC1").config.theta0   # what it adapted was kept
    lo = [p.min for p in slot.core.controller.parameters()]
    hi = [p.max for p in slot.core.controller.parameters()]
    assert all(a <= v <= b for a, v, b in zip(lo, theta, hi))


def test_a_pid_refuses_them_as_unsupported_and_keeps_them_for_dcarc():
    cfg = config(law="PID")
    core = AxisCore(cfg.axes[0], cfg.loop.period_s, extensions=RIPPLE)
    core.apply(m.LawExtensions(()), 3, 0.0, 0)
    (ev,) = core.events
    assert ev.reason is Reason.UNSUPPORTED and "DCARC1" in ev.text
    core.apply(m.SelectLaw(ControlLaw.DCARC1), 4, 0.0, 0)
    assert len(core.controller.parameters()) == 12          # the persisted set comes back


def test_gains_from_the_law_table_and_errors_that_name_the_key(tmp_path):
    cfg = load_config({"axes": {"x": {"law": {"name": "DCARC2", "k1_per_s": 300.0,
                                              "robust": {"k_p1": 25.0}}}}})
    core = AxisCore(cfg.axes[0], cfg.loop.period_s)
    law = core.controller.law
    assert (law.config.k1_per_s, law.config.robust.k_p1) == (300.0, 25.0)
    assert law.config.gamma[3] == 0.0                         # still DCARC2
    with pytest.raises(ConfigError, match=r"axes.x.law.k1 is not a gain of this law; accepted: k1_per_s"):
        load_config({"axes": {"x": {"law": {"name": "DCARC1", "k1": 1.0}}}})
    with pytest.raises(ConfigError, match=r"axes.x.law.gamma = 'fast'; a list of numbers"):
        load_config({"axes": {"x": {"law": {"gamma": "fast"}}}})
    assert set(LAWS) == set(ControlLaw) and "k_p_v_per_m" in gain_keys("PID")
    path = tmp_path / "axis.toml"
    path.write_text('[axes.x]\nlaw = "DCARC1"\n')
    assert load_config(path).axes[0].extensions_file == str(tmp_path / "x.extensions.toml")


def test_the_store_round_trips_and_refuses_a_bad_file(tmp_path):
    store = ExtensionStore("x", str(tmp_path / "sub" / "x.extensions.toml"))
    assert store.load() == ()
    store.save(RIPPLE)
    store.flush()
    assert store.writes == 1 and ExtensionStore("x", store.path).load() == RIPPLE
    store.save(())
    store.flush()
    assert ExtensionStore("x", store.path).load() == ()
    store.path.write_text('[[extensions]]\nkind = "cogging"\n')
    with pytest.raises(ConfigError, match="accepted keys"):
        store.load()
