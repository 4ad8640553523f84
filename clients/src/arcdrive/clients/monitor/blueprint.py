"""The monitor's rerun blueprint: tracking on the left, θ̂ and the ripple on the right."""
from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb

from arcdrive.protocol.messages import PAPER_THETA


def build_blueprint(theta_names: Sequence[str] = tuple(n for n, _ in PAPER_THETA)) -> rrb.Blueprint:
    tracking = rrb.Vertical(
        rrb.TimeSeriesView(origin="/tracking", name="tracking error e [m]"),
        rrb.TimeSeriesView(origin="/input", name="input u [V]"),
        rrb.TimeSeriesView(origin="/position", name="position y, y_d [m]"),
        rrb.TimeSeriesView(origin="/ripple/at_y", name="ripple Â_rᵀS_r(y(t)) [V]"),
        name="tracking",
    )
    theta = rrb.Grid(*[rrb.TimeSeriesView(origin=f"/theta/{n}", name=f"θ̂ {n}") for n in theta_names],
                     grid_columns=2, name="θ̂ with bounds")
    ripple = rrb.BarChartView(origin="/ripple/curve", name="ripple Â_rᵀS_r(x) vs position x [m]")
    right = rrb.Vertical(theta, rrb.Horizontal(ripple, rrb.TextLogView(origin="/events", name="events")),
                         row_shares=[3, 2])
    return rrb.Blueprint(rrb.Horizontal(tracking, right, column_shares=[1, 1]),
                         collapse_panels=False)
