"""Law extensions against the axis's physical ranges: a spec the wire takes but the axis cannot
mean is refused before it is applied or persisted, a persisted one is refused at start naming
the file and the spec, and an error inside the law stops that axis alone (LAW_ERROR)."""
from __future__ import annotations

import math
import threading

import pytest

from arcdrive.protocol import codec
from arcdrive.protocol import messages as m
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.enums import DriveState, EventKind, Fault, Reason
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.extensions_toml import to_toml
from arcdrive.service.config import load_config
from arcdrive.service.daemon.app import Daemon
from arcdrive.service.daemon.extensions import ExtensionStore
from arcdrive.service.drive.inprocess import InProcessDrive
from arcdrive.service.loop.axis import AxisCore
from arcdrive.service.loop.clock import MonotonicClock
from arcdrive.service.loop.runner import AxisSlot, ControlLoop
from arcdrive.service.streaming.outbox import Outbox
from arcdrive.twin import Stage

T = 0.4e-3
PP, TP = EffectKind.POSITION_PERIODIC, EffectKind.TIME_PERIODIC


def spec(kind=PP, term=Term.SIN, parameter=0.0133):
    return m.BasisSpec(kind, term, parameter, 0.0, -0.03, 0.03, 500.0)


def core(**safety) -> AxisCore:
    cfg = load_config({"loop": {"clock": "lockstep"}, "axes": {"x": {"safety": safety}}})
    return AxisCore(cfg.axes[0], cfg.loop.period_s, lockstep=True)


def answer(c: AxisCore, specs):
    told = []
    c._on_extensions = told.append
    before = c.extensions
    c.apply(m.LawExtensions(tuple(specs)), 9, 0.0, 0)
    ev = c.events[-1]
    if ev.kind is EventKind.COMMAND_REJECTED:
        assert c.extensions == before and told == []      # nothing changed, nothing persisted
    return ev


def test_a_subnormal_period_passes_the_wire_but_not_the_axis():
    bad = spec(parameter=5e-324)
    codec.encode(m.LawExtensions((bad,)))                 # the wire takes it: a number in range
    ev = answer(core(), [spec(), bad])
    assert ev.kind is EventKind.COMMAND_REJECTED and ev.reason is Reason.INFEASIBLE
    assert ev.text.startswith("extensions[1] (position_periodic sin period_m = 4.94066e-324 m): "
                              "period_m = 5e-324 is outside [2e-06, 0.38] m")


@pytest.mark.parametrize("kind, term, parameter, accepted", [
    # stroke [-0.19, 0.19] m: P from 2 counts of 1 µm to 0.38 m
    (PP, Term.COS, 2e-6, True), (PP, Term.COS, 1.9e-6, False),
    (PP, Term.SIN, 0.38, True), (PP, Term.SIN, 0.3801, False),
    # T_s = 0.4 ms: Nyquist 1250 Hz
    (TP, Term.SIN, 1249.9, True), (TP, Term.SIN, 1250.0, False),
    # v_max 2 m/s: v_s in [1 µm/s, 2 m/s]
    (EffectKind.STRIBECK, Term.STRIBECK, 1e-6, True),
    (EffectKind.STRIBECK, Term.STRIBECK, 5e-324, False),
    (EffectKind.STRIBECK, Term.STRIBECK, 2.5, False),
    (EffectKind.FRICTION_ASYMMETRY, Term.ABS_COULOMB, 1e9, True),
    (EffectKind.FRICTION_ASYMMETRY, Term.ABS_COULOMB, 1.1e9, False),
    (EffectKind.FRICTION_ASYMMETRY, Term.ABS_VELOCITY, 0.0, True),
])
def test_each_range_at_its_edge(kind, term, parameter, accepted):
    ev = answer(core(), [spec(kind, term, parameter)])
    assert (ev.kind is EventKind.COMMAND_ACCEPTED) is accepted, ev.text


def test_the_ranges_follow_the_axis_config():
    short = core(stroke_min_m=-0.01, stroke_max_m=0.01)
    assert answer(short, [spec(parameter=0.025)]).reason is Reason.INFEASIBLE    # > 0.02 m
    assert answer(short, [spec(parameter=0.0199)]).kind is EventKind.COMMAND_ACCEPTED


def test_a_persisted_file_out_of_range_is_refused_at_start_naming_file_and_spec(tmp_path):
    path = tmp_path / "x.extensions.toml"
    path.write_text(to_toml([spec(), spec(TP, Term.COS, 5000.0)]))
    cfg = load_config({"loop": {"clock": "lockstep"},
                       "axes": {"x": {"law": {"extensions_file": str(path)}}}})
    with pytest.raises(ConfigError) as err:
        Daemon(cfg, plants={"x": Stage()}).start()
    text = str(err.value)
    assert text.startswith(f"{path}: extensions[1] (time_periodic cos frequency_hz = 5000 Hz): "
                           "frequency_hz = 5000.0 is outside (0, 1250) Hz")
    assert "refuses the file at start" in text
    # the same file in range starts (the check is the range, not the file)
    path.write_text(to_toml([spec(), spec(TP, Term.COS, 50.0)]))
    assert len(ExtensionStore("x", str(path)).load()) == 2


def test_a_file_that_is_not_utf8_is_a_config_error_naming_it(tmp_path):
    path = tmp_path / "x.extensions.toml"
    path.write_bytes(to_toml([spec()]).encode().replace(b"sin", b"s\xffn"))
    with pytest.raises(ConfigError, match=rf"^law extensions of axis x: {path} is not UTF-8 text "
                                          r"\(byte \d+: 0xff\); TOML files are UTF-8$"):
        ExtensionStore("x", str(path)).load()


def two_axis_loop(bad_x: tuple):
    cfg = load_config({"loop": {"clock": "lockstep"}, "stream": {"queue_size": 100000},
                       "axes": {"x": {}, "y": {}}})
    slots = []
    for a in cfg.axes:
        # x runs a set no check would pass: the law itself must fail, and fail alone
        c = AxisCore(a, cfg.loop.period_s, extensions=bad_x if a.name == "x" else ())
        slots.append(AxisSlot(c, InProcessDrive(Stage())))
        slots[-1].inbox.put((m.Enable(), 1))
        slots[-1].inbox.put((m.Move(0.001, 0.1, 1.0), 2))   # the first move: at y = 0, φ = 0
    outbox = Outbox(100000)
    return ControlLoop(slots, cfg.loop, MonotonicClock(), outbox, cfg.stream), slots, outbox


def recorded(slot):
    """The commands the loop sends on ``slot``, each with whether the law was running."""
    out, send = [], slot.link.send
    slot.link.send = lambda cmd: (out.append((cmd, slot.core.closed)), send(cmd))[1]
    return out


def test_an_error_inside_the_law_stops_that_axis_and_the_other_runs():
    loop, (x, y), outbox = two_axis_loop((spec(parameter=5e-324),))
    with pytest.raises(ValueError, match="math domain error"):   # what the law does with it
        math.sin(0.001 / 5e-324)
    sent_x, sent_y = recorded(x), recorded(y)
    loop.run(threading.Event(), max_cycles=400)                # returns: the loop did not die
    assert x.core.faults == Fault.LAW_ERROR and x.core.state is DriveState.FAULT
    events = [i for i in iter(lambda: outbox.take(0.0), None) if i.kind == "events"]
    (raised,) = [i.message for i in events if i.message.kind is EventKind.FAULT_RAISED]
    assert {i.axis for i in events if i.message.kind is EventKind.FAULT_RAISED} == {"x"}
    assert raised.faults == Fault.LAW_ERROR
    assert raised.text == "the DCARC1 law raised ValueError: math domain error"
    n = round(raised.t_s / T)                  # from the failing cycle on, no force for x
    assert any(closed for _, closed in sent_x[:n]) and 0 < n < 400
    assert all(cmd.u_v == 0.0 and not closed for cmd, closed in sent_x[n:])
    assert x.link.state is DriveState.SWITCH_ON_DISABLED
    # y closed its loop with x and kept it closed to the end of the run (then the stop)
    closed_y = [closed for _, closed in sent_y[:400]]
    assert closed_y.index(True) < 50 and all(closed_y[closed_y.index(True):])
    assert y.core.faults == Fault.NONE and any(cmd.u_v != 0.0 for cmd, _ in sent_y)
