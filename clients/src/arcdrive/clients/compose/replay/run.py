"""The replay: the twin, driven by the recording's reference under the axis's controller.

Sans-IO: a twin (params, effects), a recording and a controller in, traces out. Each sample k:
the controller sees the twin's encoder reading y_k and the reference at k and returns u_k; the
twin holds u_k (plus the recording's ``added_input``, the EMPS pulses) over the sample. The
twin starts where the recording starts: at its first position, moving at the velocity the
first samples show (a central difference of the 4th-order 100 Hz zero-phase filtered position).

Beside it runs a baseline, in the same call: the rigid base model ``analyze --twin-out`` writes
beside the twin (TWIN.base.toml, the base fit alone), or, without one, the twin without what a
base model lacks: stiction = f_c (no Stribeck), no undeclared effect; the declared ripple and
the offset Δ (eq. 4) stay.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from arcdrive.clients.ident.recording import Recording
from arcdrive.protocol.errors import AnalysisError
from arcdrive.service.trajectory.base import TrajectorySample
from arcdrive.twin import Effects, Stage, StageParams
from arcdrive.twin.effects import Disturbance
from arcdrive.twin.plant import initial_state

from .figures import Figures, figures, measured_filtered


class ReplayLaw(Protocol):
    name: str

    def reset(self, y0_m: float, v0_mps: float = 0.0) -> None: ...

    def step(self, y_m: float, ref: TrajectorySample) -> float: ...


@dataclass(frozen=True, slots=True)
class Trace:
    """One simulated run: position (encoder) and input at every sample of the recording."""

    y_m: np.ndarray
    u: np.ndarray
    elapsed_s: float


@dataclass(frozen=True, slots=True)
class ReplayResult:
    controller: str
    time_s: np.ndarray
    reference_m: np.ndarray
    measured_y_m: np.ndarray
    measured_u: np.ndarray
    twin: Trace
    rigid: Trace
    twin_figures: Figures
    rigid_figures: Figures

    def to_dict(self) -> dict:
        out = {"controller": self.controller, "samples": int(self.time_s.size),
               "duration_s": float(self.time_s[-1] - self.time_s[0]),
               **self.twin_figures.as_dict(),
               "rigid": self.rigid_figures.as_dict(),
               "elapsed_s": {"twin": self.twin.elapsed_s, "rigid": self.rigid.elapsed_s}}
        return out


def rigid_base(params: StageParams, effects: Effects) -> tuple[StageParams, Effects]:
    """The twin as the base model sees it: no Stribeck, only the declared disturbance."""
    fr = dataclasses.replace(params.friction, stiction_v=params.friction.coulomb_v)
    declared = tuple(e for e in effects.additive if isinstance(e, Disturbance))
    return dataclasses.replace(params, friction=fr), Effects(declared)


def references(rec: Recording) -> list[TrajectorySample]:
    """y_d with ẏ_d and ÿ_d by five-point central differences (the recording holds y_d only;
    a law's feedforward is sensitive to them, and the three-point ones miss ÿ_d by 3e-4 m/s²
    on the paper's sinusoid at 2.5 kHz); at rest where y_d does not change."""
    if rec.reference_m is None:
        raise AnalysisError(f"{rec.source}: a replay needs the reference; map it with --columns reference=COL")
    t, r = rec.time_s, rec.reference_m
    v, a = derivatives(r, float(np.median(np.diff(t))))
    rest = np.r_[np.diff(r) == 0.0, True] & np.r_[True, np.diff(r) == 0.0]
    return [TrajectorySample(float(ti), float(ri), float(vi), float(ai), bool(si))
            for ti, ri, vi, ai, si in zip(t - t[0], r, v, a, rest)]


def derivatives(y: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivative, fourth order inside (five-point stencils), second order at
    the two samples of each end."""
    v, a = np.gradient(y, h), np.gradient(np.gradient(y, h), h)
    if y.size >= 5:
        v[2:-2] = (-y[4:] + 8.0 * y[3:-1] - 8.0 * y[1:-3] + y[:-4]) / (12.0 * h)
        a[2:-2] = (-y[4:] + 16.0 * y[3:-1] - 30.0 * y[2:-2] + 16.0 * y[1:-3] - y[:-4]) / (12.0 * h * h)
    return v, a


def simulate(params: StageParams, effects: Effects, rec: Recording, law: ReplayLaw,
             refs: list[TrajectorySample], v0_mps: float) -> Trace:
    """Closed loop over every sample of ``rec``: law on the twin's encoder, twin under the law."""
    stage = Stage(params, effects, x0_m=float(rec.position_m[0]))
    stage.state = initial_state(float(rec.position_m[0]), v0_mps)
    added = rec.added_input.tolist() if rec.added_input is not None else [0.0] * len(rec)
    n = len(rec)
    ys, us = [0.0] * n, [0.0] * n
    t0 = time.perf_counter()
    y = stage.read_m()
    law.reset(y, v0_mps)
    step, control = stage.step, law.step
    for k in range(n):
        u = control(y, refs[k]) + added[k]
        ys[k], us[k] = y, u
        y = step(u)
    return Trace(np.asarray(ys), np.asarray(us), time.perf_counter() - t0)


def replay(params: StageParams, effects: Effects, rec: Recording, make_law,
           baseline: tuple[StageParams, Effects] | None = None) -> ReplayResult:
    """The twin and its baseline (``rigid_base`` of the twin when None), each under a fresh
    ``make_law()``, on ``rec``."""
    if abs(params.options.sample_period_s * rec.sample_rate_hz - 1.0) > 0.01:
        raise AnalysisError(f"{rec.source}: sampled at {rec.sample_rate_hz:g} Hz, but the twin steps "
                            f"{params.options.sample_period_s:g} s; replay it on a twin of that rate")
    refs = references(rec)
    y_f = measured_filtered(rec)
    v0 = float((y_f[2] - y_f[0]) / (rec.time_s[2] - rec.time_s[0]))
    if rec.position_m[0] == rec.position_m[1] == rec.position_m[2]:
        v0 = 0.0                                   # at rest (held, or stuck): start stuck
    twin_law, rigid_law = make_law(), make_law()
    twin = simulate(params, effects, rec, twin_law, refs, v0)
    rigid = simulate(*(baseline or rigid_base(params, effects)), rec, rigid_law, refs, v0)
    return ReplayResult(twin_law.name, rec.time_s, rec.reference_m, rec.position_m, rec.input, twin, rigid,
                        figures(rec, y_f, twin.y_m, twin.u), figures(rec, y_f, rigid.y_m, rigid.u))
