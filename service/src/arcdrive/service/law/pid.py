"""PID with fixed feedforward, the paper's baseline (eq. 37, gains from eq. 36).

    u = theta1(0) y_d'' + theta2(0) y' + theta3(0) S_f(y') - K_p e - K_i int(e) dt - K_d e'

y' is the measured velocity (difference of two positions over T_s), as on the rig.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.settings import setting
from arcdrive.service.law.command import Command, Parameter
from arcdrive.service.law.regressor import s_f
from arcdrive.service.trajectory.base import TrajectorySample


def pole_placement_gains(pole_rad_s: float, mass: float) -> tuple[float, float, float]:
    """(K_p, K_i, K_d) that put all three roots of eq. (36) at -pole for inertia ``mass``."""
    return 3.0 * pole_rad_s ** 2 * mass, pole_rad_s ** 3 * mass, 3.0 * pole_rad_s * mass


@dataclass(frozen=True, slots=True)
class PidConfig:
    k_p_v_per_m: float = setting(5.4e3, "K_p; poles at -300 for theta1 = 0.02 (law/PAPER.md "
                                 "item 5)", lo=0.0)
    k_i_v_per_m_per_s: float = setting(5.4e5, "K_i", lo=0.0)
    k_d_v_per_m_s: float = setting(18.0, "K_d", lo=0.0)
    mass_ff: float = setting(0.05, "mass feedforward theta1(0), V/(m/s^2)")
    viscous_ff: float = setting(0.25, "viscous feedforward theta2(0), V/(m/s)")
    coulomb_ff: float = setting(0.06, "Coulomb feedforward theta3(0), V")
    sample_period_s: float = 0.4e-3

    def __post_init__(self) -> None:
        if min(self.k_p_v_per_m, self.k_i_v_per_m_per_s, self.k_d_v_per_m_s) < 0 or self.sample_period_s <= 0:
            raise ConfigError("pid: gains must be >= 0 and sample_period_s > 0")

    @classmethod
    def from_poles(cls, pole_rad_s: float, mass: float = 0.02, **changes) -> "PidConfig":
        kp, ki, kd = pole_placement_gains(pole_rad_s, mass)
        return cls(k_p_v_per_m=kp, k_i_v_per_m_per_s=ki, k_d_v_per_m_s=kd, **changes)


class PidState(NamedTuple):
    e_integral: float
    y_prev_m: float
    e_prev_m: float | None


class Pid:
    """``step(state, y_m, ref) -> (state, Command)``, no I/O, no clock."""

    splits = False                            # sends u every cycle
    supports_extensions = False               # fixed feedforward: nothing adapts an extension

    def __init__(self, config: PidConfig | None = None) -> None:
        self.config = config or PidConfig()

    def parameters(self, state: PidState) -> tuple[Parameter, ...]:
        """Nothing adapts in the PID."""
        return ()

    def extended(self, extensions, state):
        raise ConfigError("the PID adapts nothing, so it takes no law extensions; select DCARC1 "
                          "or DCARC2")

    def initial_state(self, y0_m: float) -> PidState:
        return PidState(0.0, y0_m, None)

    def step(self, state: PidState, y_m: float, ref: TrajectorySample,
             dt_s: float | None = None) -> tuple[PidState, Command]:
        """``dt_s``: time since the previous step, when it was not one T_s."""
        c = self.config
        dt = dt_s or c.sample_period_s
        e = y_m - ref.y_m
        v = (y_m - state.y_prev_m) / dt
        e_dot = v - ref.v_mps
        integral = state.e_integral
        if state.e_prev_m is not None:
            integral += 0.5 * (e + state.e_prev_m) * dt                  # trapezoid
        u_ff = c.mass_ff * ref.a_mps2 + c.viscous_ff * v + c.coulomb_ff * s_f(v)
        u_fb = -c.k_p_v_per_m * e - c.k_i_v_per_m_per_s * integral - c.k_d_v_per_m_s * e_dot
        return PidState(integral, y_m, e), Command(u_ff + u_fb, e, e_dot, u_ff, u_fb)
