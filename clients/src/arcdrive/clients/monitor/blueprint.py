"""The monitor's rerun blueprint, as an operator tuning an axis reads it.

Left, against loop time: e [µm], u [V], y and y_d [mm], the ripple estimate at y(t) [mV].
Right: where each θ̂ sits in its projection box (0 % = θ_min, 100 % = θ_max, eq. 9), each θ̂
in its own unit beside the twin's true value where stated, the θ̂ of the law's extensions
(what ``augment`` added) in a row of their own, the ripple estimate Â_rᵀS_r(x) as a curve
over the positions visited, and the event log. With ``runs``, one column per run, each with
its own θ̂ (``run_theta``), against the time since the run's first trajectory started
(``RUN_TIMELINE``), and the tracking errors of all runs overlaid on top, so that before and
after read at once, cycle for cycle.

View names use only characters the viewer's built-in font draws (``VIEW_CHARSET``).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import rerun.blueprint as rrb

from arcdrive.protocol.messages import PAPER_THETA
from arcdrive.clients.monitor.ripple import RIPPLE_NAMES
from arcdrive.clients.monitor.sink import PATHS, RUN_TIMELINE, SERIES, TIMELINE, unit_label

THETA_DEFAULT = tuple(PAPER_THETA)
# the viewer's only font is Inter: an unknown glyph is a panic, not a box (rerun 0.41)
VIEW_CHARSET = frozenset(" !%()+,-./0123456789:;=<>?[]_" "abcdefghijklmnopqrstuvwxyz"
                         "ABCDEFGHIJKLMNOPQRSTUVWXYZ" "µθ·²³−±")
_NO_LEGEND = rrb.PlotLegend(visible=False)
# the plots get the screen; the time panel stays as a bar (play, follow, scrub), following the
# newest data, so a live run and a saved file both open on the latest ripple curve
def _panels(timeline: str) -> tuple:
    return (rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"),
            rrb.TimePanel(state="collapsed", timeline=timeline, play_state="following"))


RIPPLE_SET = frozenset(RIPPLE_NAMES)
PAPER_SET = frozenset(name for name, _ in PAPER_THETA)


def _series_view(key: str, prefix: str, title: str, legend: bool = False) -> rrb.TimeSeriesView:
    _, _, unit, _ = SERIES[key]
    return rrb.TimeSeriesView(origin=prefix + PATHS[key], name=f"{title} [{unit}]",
                              plot_legend=None if legend else _NO_LEGEND)


def _theta_views(prefix: str, theta: Sequence[tuple[str, str]]) -> list[rrb.View]:
    views = []
    for name, unit in theta:
        shown = f" [{unit_label(unit)}]" if unit else ""
        views.append(rrb.TimeSeriesView(origin=prefix + PATHS["theta"].format(name=name),
                                        name=f"{name}{shown}", plot_legend=_NO_LEGEND))
    return views


def _box_view(prefix: str, names: Sequence[str], title: str) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(origin=prefix + "/theta_box", name=title,
                              contents=[prefix + PATHS["theta_box"].format(name=n) for n in names],
                              axis_y=rrb.ScalarAxis(range=(-5.0, 105.0)),
                              plot_legend=rrb.PlotLegend(rrb.Corner2D.LeftTop))


def run_column(prefix: str = "", theta: Sequence[tuple[str, str]] = THETA_DEFAULT,
               label: str = "") -> rrb.Container:
    head = f"{label}: " if label else ""
    paper = [(n, u) for n, u in theta if n in PAPER_SET]
    extensions = [(n, u) for n, u in theta if n not in PAPER_SET]
    tracking = rrb.Vertical(
        _series_view("e", prefix, f"{head}tracking error e"),
        _series_view("u", prefix, f"{head}input u"),
        _series_view("position", prefix, f"{head}position y, y_d", legend=True),
        _series_view("ripple_at_y", prefix, f"{head}ripple estimate at y(t)"),
        row_shares=[3, 2, 2, 2], name=f"{head}tracking")
    groups = [([n for n, _ in paper if n not in RIPPLE_SET], "M, B, A_f, d_n"),
              ([n for n, _ in paper if n in RIPPLE_SET], "ripple weights"),
              ([n for n, _ in extensions], "law extensions")]
    box = rrb.Horizontal(*[_box_view(prefix, names, f"{head}{what} in their box [%: 0 = min, 100 = max]")
                           for names, what in groups if names])
    grid = rrb.Grid(*_theta_views(prefix, paper), grid_columns=5, name=f"{head}estimates (green: true)")
    curve = rrb.Spatial2DView(origin=prefix + PATHS["ripple_curve"],
                              name=f"{head}ripple estimate over position x [mm, mV]")
    events = rrb.TextLogView(origin=prefix + PATHS["events"], name=f"{head}events")
    rows, shares = [box, grid], [2, 3]
    if extensions:
        rows.append(rrb.Grid(*_theta_views(prefix, extensions), grid_columns=5,
                             name=f"{head}law extensions: learned effects"))
        shares.append(2)
    adaptation = rrb.Vertical(*rows, rrb.Horizontal(curve, events, column_shares=[3, 2]),
                              row_shares=[*shares, 2], name=f"{head}adaptation")
    return rrb.Horizontal(tracking, adaptation, column_shares=[2, 3], name=label or "run")


def build_blueprint(theta: Sequence[tuple[str, str]] = THETA_DEFAULT,
                    runs: Sequence[str] = (),
                    run_theta: Mapping[str, Sequence[tuple[str, str]]] | None = None) -> rrb.Blueprint:
    """One run (paths without a prefix), or ``runs`` side by side under /<run>/…, each with
    the θ̂ of ``run_theta[run]`` (``theta`` where not given), against ``RUN_TIMELINE``."""
    if not runs:
        return rrb.Blueprint(run_column("", theta), *_panels(TIMELINE))
    run_theta = run_theta or {}
    overlay = rrb.TimeSeriesView(origin="/", contents=[f"/{r}{PATHS['e']}" for r in runs],
                                 name=f"tracking error e, {' and '.join(runs)} [µm]",
                                 plot_legend=rrb.PlotLegend(rrb.Corner2D.RightTop))
    columns = rrb.Horizontal(*[run_column(f"/{r}", run_theta.get(r, theta), r) for r in runs])
    return rrb.Blueprint(rrb.Vertical(overlay, columns, row_shares=[1, 4]), *_panels(RUN_TIMELINE))


def view_names(blueprint: rrb.Blueprint, containers: bool = False) -> list[str]:
    """The name of every view in ``blueprint`` (and of every container, if asked)."""
    names: list[str] = []

    def walk(node) -> None:
        if isinstance(node, rrb.View) or containers:
            names.append(str(node.name))
        if isinstance(node, rrb.Container):
            for child in node.contents:
                walk(child)
    walk(blueprint.root_container)
    return names
