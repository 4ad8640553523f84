"""The blueprint follows the θ̂ that arrive: a law extended by ``augment`` gets a panel for each
of its extensions' θ̂, per run where runs are compared; the paper's θ̂ alone change nothing."""
from __future__ import annotations

from arcdrive.clients.monitor.blueprint import build_blueprint, view_names
from arcdrive.clients.monitor.sink import RerunSink
from arcdrive.clients.monitor.stream import LiveBlueprint
from arcdrive.protocol.messages import PAPER_THETA, Estimates, ThetaEntry
from test_monitor_sink import AllColumns

EXTENSIONS = (("x1_tp_s", "V"), ("x2_tp_c", "V"), ("x5_stribeck_sv", "V"))


class Blueprints(AllColumns):
    def __init__(self) -> None:
        super().__init__()
        self.blueprints: list = []

    def send_blueprint(self, blueprint, make_active=True, make_default=True) -> None:
        assert make_active and make_default
        self.blueprints.append(blueprint)


def _estimates(theta) -> Estimates:
    return Estimates(0.01, tuple(ThetaEntry(n, u, 0.0, -1.0, 1.0) for n, u in theta))


def test_the_paper_theta_keep_the_blueprint_and_extensions_get_their_panels():
    rec = Blueprints()
    sink = RerunSink(rec, on_theta=LiveBlueprint(rec).for_run())
    sink.estimates([_estimates(PAPER_THETA)])
    assert rec.blueprints == []                               # the shipped one lays them out
    sink.estimates([_estimates(tuple(PAPER_THETA) + EXTENSIONS)])
    sink.estimates([_estimates(tuple(PAPER_THETA) + EXTENSIONS)])
    assert len(rec.blueprints) == 1                           # once, when they came
    names = view_names(rec.blueprints[0], containers=True)
    assert {"x1_tp_s [V]", "x2_tp_c [V]", "x5_stribeck_sv [V]"} <= set(names)
    assert "law extensions: learned effects" in names
    assert "law extensions in their box [%: 0 = min, 100 = max]" in names
    assert not set(view_names(build_blueprint())) & {"x1_tp_s [V]"}


def test_compared_runs_each_get_their_own_theta_panels():
    rec = Blueprints()
    live = LiveBlueprint(rec, ("before", "after"))
    before = RerunSink(rec, run="before", on_theta=live.for_run("before"))
    after = RerunSink(rec, run="after", on_theta=live.for_run("after"))
    before.estimates([_estimates(PAPER_THETA)])
    after.estimates([_estimates(tuple(PAPER_THETA) + EXTENSIONS)])
    assert len(rec.blueprints) == 1
    names = view_names(rec.blueprints[0])
    assert "after: x1_tp_s [V]" not in names and "x1_tp_s [V]" in names   # titles name no run
    assert "tracking error e, before and after [µm]" in names
    assert len([n for n in names if n == "x1_tp_s [V]"]) == 1             # in the after column only
    assert len(names) == 2 * len(view_names(build_blueprint())) + 1 + 3 + 1
