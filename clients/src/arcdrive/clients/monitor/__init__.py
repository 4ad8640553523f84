"""``arcdrive monitor``: telemetry and θ̂ of a running daemon, logged to rerun in columns.

Entity paths (all on the ``loop_time`` timeline, a duration from the loop's own t_s; under a
run's prefix, /before/…, also on ``run_time``, from the run's first trajectory cycle):

    /tracking/e          e = y − y_d, m (Xu & Yao 2000, eq. 11)
    /input/u             u, V
    /position/y          [y, y_d], m
    /theta/<name>        [θ̂_i, θ_i,min, θ_i,max] for each adapted parameter (eq. 9 bounds)
    /ripple/at_y         Â_rᵀ S_r(y) at the measured position of every sample, V
    /ripple/curve        BarChart of Â_rᵀ S_r(x) over a position grid (abscissa x in m), V
    /events              TextLog of sequence gaps, faults and command events

S_r(x) = [sin ωx, cos ωx, sin 3ωx, cos 3ωx, sin 5ωx, cos 5ωx], ω = 2π/P, P = 0.06 m (NOTES 4).
"""
from arcdrive.clients.monitor.blueprint import build_blueprint
from arcdrive.clients.monitor.ripple import RIPPLE_NAMES, ripple_force, ripple_regressor
from arcdrive.clients.monitor.sink import PATHS, TIMELINE, RerunSink

__all__ = ["PATHS", "RIPPLE_NAMES", "RerunSink", "TIMELINE", "build_blueprint", "ripple_force",
           "ripple_regressor"]
