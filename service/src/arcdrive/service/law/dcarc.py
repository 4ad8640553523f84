"""Desired Compensation Adaptive Robust Control (Sec. 4, implemented as in Sec. 5.3).

    e = y - y_d,  p = e' + k1 e                                   (12)
    u = u_a + u_s,  u_a = -phi_d^T theta_hat                      (20)
    u_s = -k_s' p,  k_s' from eq. (38)
    theta_hat update: eq. (31) (velocity-free), then projection eq. (29)

e' is measured as the paper does: the difference of two positions over T_s. It enters u_s only;
the estimates never use it (Remark 2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import NamedTuple

from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.messages import BasisSpec
from arcdrive.protocol.settings import setting
from arcdrive.service.law import extensions as ext
from arcdrive.service.law.command import Command, Parameter
from arcdrive.service.law.projection import project
from arcdrive.service.law.regressor import (
    PAPER_HARMONICS, PAPER_PITCH_M, SF_GAIN_S_PER_M, parameter_names)
from arcdrive.service.law.robust import RobustGains, error_terms, h_bound, norm, robust_u
from arcdrive.service.trajectory.base import TrajectorySample

# eq. (34): bounds; Sec. 5.3: initial estimates (theta5(0) = 0, law/PAPER.md item 3) and rates.
THETA_MIN = tuple(1e-2 * v for v in (1, 15, 5, -7, -7, -7, -7, -7, -7, -100))
THETA_MAX = tuple(1e-2 * v for v in (10, 35, 9, 7, 7, 7, 7, 7, 7, 100))
THETA0 = (0.05, 0.25, 0.06, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
GAMMA_DCARC1 = (25.0, 10.0, 10.0, 500.0, 500.0, 500.0, 500.0, 100.0, 100.0, 1200.0)
GAMMA_DCARC2 = (25.0, 10.0, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1200.0)


@dataclass(frozen=True, slots=True)
class DcarcConfig:
    k1_per_s: float = setting(400.0, "k1 of eq. (12)", lo=0.0, lo_open=True)
    robust: RobustGains = field(default_factory=RobustGains)
    theta_min: tuple[float, ...] = setting(THETA_MIN, "lower bounds of theta, eq. (34)")
    theta_max: tuple[float, ...] = setting(THETA_MAX, "upper bounds of theta, eq. (34)")
    theta0: tuple[float, ...] = setting(THETA0, "initial estimates theta(0), Sec. 5.3")
    gamma: tuple[float, ...] = setting(GAMMA_DCARC1, "diagonal of Gamma, the adaptation rates "
                                       "(DCARC2: no ripple adaptation)")
    sample_period_s: float = 0.4e-3                        # Delta T
    pitch_m: float = setting(PAPER_PITCH_M, "magnet pitch of the ripple regressor")
    harmonics: tuple[int, ...] = setting(PAPER_HARMONICS, "ripple harmonics the regressor adapts")
    extensions: tuple[BasisSpec, ...] = ()                 # law extensions (extensions.py)

    def __post_init__(self) -> None:
        n = 4 + 2 * len(self.harmonics)
        for name in ("theta_min", "theta_max", "theta0", "gamma"):
            if len(getattr(self, name)) != n:
                raise ConfigError(f"dcarc.{name} has {len(getattr(self, name))} entries; "
                                  f"{n} are needed for harmonics {self.harmonics}")
        lo, hi = self.all_min, self.all_max
        for i, (l, h, t0, g) in enumerate(zip(lo, hi, self.all_theta0, self.all_gamma)):
            if not l < h:
                raise ConfigError(f"dcarc theta_min[{i}] = {l} must be below theta_max[{i}] = {h}")
            if not l <= t0 <= h:
                raise ConfigError(f"dcarc theta0[{i}] = {t0} lies outside [{l}, {h}]")
            if g < 0:
                raise ConfigError(f"dcarc gamma[{i}] = {g}; adaptation rates must be >= 0")
        if self.k1_per_s <= 0 or self.sample_period_s <= 0:
            raise ConfigError("dcarc: k1_per_s and sample_period_s must be > 0")

    @property
    def all_min(self) -> tuple[float, ...]:
        return self.theta_min + tuple(e.theta_min for e in self.extensions)

    @property
    def all_max(self) -> tuple[float, ...]:
        return self.theta_max + tuple(e.theta_max for e in self.extensions)

    @property
    def all_theta0(self) -> tuple[float, ...]:
        return self.theta0 + tuple(e.theta0 for e in self.extensions)

    @property
    def all_gamma(self) -> tuple[float, ...]:
        return self.gamma + tuple(e.rate for e in self.extensions)

    @classmethod
    def dcarc1(cls, **changes) -> "DcarcConfig":
        """DCARC1: adapts the ripple weights (Sec. 5.3)."""
        return cls(gamma=GAMMA_DCARC1, **changes)

    @classmethod
    def dcarc2(cls, **changes) -> "DcarcConfig":
        """DCARC2: the same law with Gamma = 0 on the ripple weights (Sec. 5.3)."""
        return cls(gamma=GAMMA_DCARC2, **changes)

    def with_extensions(self, extensions: tuple[BasisSpec, ...]) -> "DcarcConfig":
        return replace(self, extensions=tuple(extensions))


class DcarcState(NamedTuple):
    theta: tuple[float, ...]          # theta_hat after the last update
    y_prev_m: float                   # last measured position (for the velocity difference)
    e_prev_m: float | None            # e at the previous sample (None before the first)
    phi_prev: tuple[float, ...]       # phi_d at the previous sample


class Dcarc:
    """The DCARC law: ``step(state, y_m, ref) -> (state, Command)``, no I/O, no clock."""

    supports_extensions = True
    splits = True       # u_a ahead by the master, u_s on the drive (protocol/can/horizon.py)

    def __init__(self, config: DcarcConfig | None = None) -> None:
        self.config = cfg = config or DcarcConfig()
        self._lo, self._hi = list(cfg.all_min), list(cfg.all_max)
        self._gamma = list(cfg.all_gamma)
        # ||theta_M|| of eq. (25): the size of the parameter box
        self._theta_range_norm = norm([h - l for l, h in zip(self._lo, self._hi)])
        self.names = parameter_names(cfg.harmonics) + ext.names(cfg.extensions)
        # what phi_d needs of the configuration, computed once: k w of each harmonic, w = 2 pi / P
        # (the same products regressor.s_r forms, so phi is the same float)
        w = 2.0 * math.pi / cfg.pitch_m
        self._kw = tuple(k * w for k in cfg.harmonics)
        self._knots = ext.knots(cfg.extensions)

    def phi(self, ref: TrajectorySample) -> list[float]:
        """phi_d of eq. (20) (``regressor.phi_d``, the same floats), then the extensions'."""
        y, v = ref.y_m, ref.v_mps
        phi = [-ref.a_mps2, -v, -((2.0 / math.pi) * math.atan(SF_GAIN_S_PER_M * v))]
        for kw in self._kw:
            phi.append(-math.sin(kw * y))
            phi.append(-math.cos(kw * y))
        phi.append(1.0)
        if self.config.extensions:
            phi.extend(-ext.phi_k(s, ref.t_s, y, v, self._knots) for s in self.config.extensions)
        return phi

    def parameters(self, state: DcarcState) -> tuple[Parameter, ...]:
        """θ̂ with names, units and projection bounds, in order (eq. 5, then the extensions)."""
        return tuple(Parameter(n, u, v, lo, hi) for (n, u), v, lo, hi
                     in zip(self.names, state.theta, self._lo, self._hi))

    def extended(self, extensions: tuple[BasisSpec, ...],
                 state: DcarcState) -> tuple["Dcarc", DcarcState]:
        """This law with ``extensions`` instead of its own, and ``state`` carried over: the
        paper's θ̂ as adapted so far, each extension's θ̂_k from its theta0."""
        law = Dcarc(self.config.with_extensions(extensions))
        n = len(self.config.theta0)
        theta = tuple(state.theta[:n]) + tuple(e.theta0 for e in extensions)
        return law, state._replace(theta=theta, e_prev_m=None, phi_prev=())

    def initial_state(self, y0_m: float) -> DcarcState:
        return DcarcState(tuple(self.config.all_theta0), y0_m, None, ())

    def update(self, theta: tuple[float, ...], phi0: list[float] | tuple[float, ...], e0: float,
               phi1: list[float], e1: float, dt_s: float | None = None) -> list[float]:
        """Eq. (31) over one sample [t0, t1], then eq. (29).

        With e taken linear over the sample and the integrals by the trapezoid rule:
            k1 int(phi e) dt  ~  k1 T (phi0 e0 + phi1 e1) / 2
            [phi e]_t0^t1     =  phi1 e1 - phi0 e0
            int(phi' e) dt    ~  (phi1 - phi0) (e0 + e1) / 2
        The last form integrates phi' exactly, so steps of y_d'' (point-to-point moves) are
        handled without a derivative of the trajectory.
        """
        k1_half_t = 0.5 * self.config.k1_per_s * (dt_s or self.config.sample_period_s)
        e_mean = 0.5 * (e0 + e1)
        raw = [
            th + g * (k1_half_t * (p0 * e0 + p1 * e1) + (p1 * e1 - p0 * e0) - (p1 - p0) * e_mean)
            for th, g, p0, p1 in zip(theta, self._gamma, phi0, phi1)
        ]
        return project(raw, self._lo, self._hi)

    def desired(self, ref: TrajectorySample) -> tuple[list[float], float]:
        """φ_d and h of the reference alone (eq. 20, 38): what a horizon element needs
        besides θ̂, so the master computes it ahead of the sample."""
        phi = self.phi(ref)
        h = h_bound(self._theta_range_norm, math.sqrt(sum([f * f for f in phi])),
                    self.config.robust.delta_d_v)
        return phi, h

    def adapt(self, state: DcarcState, y_m: float, y_d_m: float, v_d_mps: float,
              phi: list[float], dt_s: float | None = None) -> tuple[DcarcState, float, float]:
        """e and p of eq. (12) at one measured sample, and θ̂ after eq. (31) and (29)."""
        cfg = self.config
        dt = dt_s or cfg.sample_period_s
        e, p = error_terms(y_m, state.y_prev_m, dt, y_d_m, v_d_mps, cfg.k1_per_s)  # eq. (12)
        if state.e_prev_m is None:
            theta = list(state.theta)
        else:
            theta = self.update(state.theta, state.phi_prev, state.e_prev_m, phi, e, dt_s)
        return DcarcState(tuple(theta), y_m, e, tuple(phi)), e, p

    def step(self, state: DcarcState, y_m: float, ref: TrajectorySample,
             dt_s: float | None = None) -> tuple[DcarcState, Command]:
        """``dt_s``: time since the previous step when it was not one T_s (a loop that skipped
        deadlines); the velocity difference and the eq. (31) integral span that time."""
        phi, h = self.desired(ref)
        new_state, e, p = self.adapt(state, y_m, ref.y_m, ref.v_mps, phi, dt_s)
        u_a = -sum([f * t for f, t in zip(phi, new_state.theta)])        # eq. (20)
        u_s = robust_u(p, h, self.config.robust)                         # eq. (38)
        return new_state, Command(u_a + u_s, e, p, u_a, u_s, h)
