"""Closed loop in one process: the controller's command drives the twin for one sample, the
twin's encoder reading goes back to the controller. No clock: it runs as fast as it computes."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from arcdrive.service.law import Controller
from arcdrive.clients.compose.metrics import Indices, indices
from arcdrive.service.trajectory import Trajectory
from arcdrive.twin import Stage


@dataclass(frozen=True)
class Run:
    """Every sample of one closed-loop run (arrays of equal length)."""

    t_s: np.ndarray
    y_d_m: np.ndarray
    v_d_mps: np.ndarray
    a_d_mps2: np.ndarray
    y_m: np.ndarray
    u_V: np.ndarray
    e_m: np.ndarray
    p_mps: np.ndarray
    at_rest: np.ndarray
    theta: np.ndarray | None          # (samples, n_theta) for adaptive laws
    theta_names: list[tuple[str, str]] | None
    theta_min: tuple[float, ...] | None
    theta_max: tuple[float, ...] | None

    def indices(self) -> Indices:
        return indices(self.t_s, self.e_m, self.u_V, self.at_rest)

    def theta_within_bounds(self) -> bool | None:
        if self.theta is None:
            return None
        lo, hi = np.asarray(self.theta_min), np.asarray(self.theta_max)
        return bool(np.all(self.theta >= lo) and np.all(self.theta <= hi))


def run_closed_loop(controller: Controller, stage: Stage, trajectory: Trajectory,
                    duration_s: float | None = None) -> Run:
    ts = stage.sample_period_s
    n = int(round((duration_s if duration_s is not None else trajectory.duration_s) / ts))
    y = stage.read_m()
    controller.reset(y)
    adaptive = controller.theta is not None
    cols = np.empty((n, 9))
    thetas = np.empty((n, len(controller.theta))) if adaptive else None
    for k in range(n):
        ref = trajectory.sample(k * ts)
        cmd = controller.step(y, ref)
        cols[k] = (ref.t_s, ref.y_m, ref.v_mps, ref.a_mps2, y, cmd.u_V, cmd.e_m, cmd.p_mps, ref.at_rest)
        if adaptive:
            thetas[k] = controller.theta
        y = stage.step(cmd.u_V)
    params = controller.parameters()
    return Run(
        t_s=cols[:, 0], y_d_m=cols[:, 1], v_d_mps=cols[:, 2], a_d_mps2=cols[:, 3], y_m=cols[:, 4],
        u_V=cols[:, 5], e_m=cols[:, 6], p_mps=cols[:, 7], at_rest=cols[:, 8].astype(bool),
        theta=thetas,
        theta_names=[(p.name, p.unit) for p in params] if adaptive else None,
        theta_min=tuple(p.min for p in params) if adaptive else None,
        theta_max=tuple(p.max for p in params) if adaptive else None,
    )
