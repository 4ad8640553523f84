"""A small, honest simulator of the paper's stage for the analyzer's tests.

    M ÿ = u(t - delay) - B ẏ - A_f S_f(ẏ) - F_r(y) + w(t) + effect(y, ẏ, t)

with S_f(v) = (2/π) atan(1000 v), F_r the 1st/3rd/5th harmonics of a 60 mm pitch (±0.02 V
size), w a small white force disturbance, sampled at T_s = 0.4 ms with the input held between
samples (zero-order hold) and the position quantized to 1 µm. A PD + feedforward position loop
(feedforward from the *nominal* M, B, A_f, no ripple) follows a ramped multi-sine over a 0.4 m
stroke. The plant is integrated by the midpoint rule with two sub-steps per sample.

Several configurations run at once as one vectorized simulation (one column per config), so
the test suite pays for one time loop, not one per case. Every effect is off unless set.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

TS_S = 4e-4
QUANTUM_M = 1e-6
PITCH_M = 0.06
# (harmonic, sin amplitude V, cos amplitude V); F_r(y) = Σ a sin(kωy) + b cos(kωy)
RIPPLE = ((1, 0.02, -0.012), (3, -0.015, 0.01), (5, 0.01, 0.008))
SUBSTEPS = 2


@dataclass(frozen=True, slots=True)
class Stage:
    """One configuration: the nominal plant and the effects it holds (the model is not told)."""

    M: float = 0.06
    B: float = 0.25
    A_f: float = 0.06
    noise_v: float = 0.002  # rms of the white force disturbance, V per sample
    # position_periodic: -amp sin(2π y / period)
    pp_amp_v: float = 0.0
    pp_period_m: float = 1.0
    # time_periodic: -amp sin(2π f t)
    tp_amp_v: float = 0.0
    tp_freq_hz: float = 1.0
    # position_spring: -k (y - centre)
    spring_v_per_m: float = 0.0
    spring_centre_m: float = 0.0
    # friction_asymmetry: viscous B ± dB and Coulomb A_f ± dA for ±v
    asym_dB: float = 0.0
    asym_dA: float = 0.0
    # stribeck: -excess S_f(v) exp(-(v/vs)²)
    stribeck_v: float = 0.0
    stribeck_vs_mps: float = 0.01
    # input_delay
    delay_s: float = 0.0
    # parameter_drift: at t0, M += dM, and a constant force -dd appears
    drift_t_s: float = 1e9
    drift_dM: float = 0.0
    drift_dd_v: float = 0.0


def reference(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A multi-sine over ±0.19 m, amplitude ramped in over the first 1.5 s; y, ẏ, ÿ."""
    comps = ((0.6, 0.11, 0.0), (0.25, 0.37, 1.0), (0.1, 1.3, 2.0), (0.04, 3.1, 0.5))
    y = 0.19 * sum(a * np.sin(2 * np.pi * f * t + p) for a, f, p in comps)
    ramp = np.where(t < 1.5, 0.5 - 0.5 * np.cos(np.pi * np.minimum(t, 1.5) / 1.5), 1.0)
    y = y * ramp
    v = np.gradient(y, t)
    a = np.gradient(v, t)
    return y, v, a


def sf(v):
    return (2.0 / np.pi) * np.arctan(1000.0 * v)


def simulate(stages: list[Stage], duration_s: float = 20.0, seed: int = 0) -> dict[str, np.ndarray]:
    """Run every stage on the same reference; returns time_s (n,), and (n, K) position_m, input_v, reference_m."""
    K = len(stages)
    P = {f.name: np.array([getattr(s, f.name) for s in stages], float) for f in fields(Stage)}
    n = int(round(duration_s / TS_S))
    t = np.arange(n) * TS_S
    yd, vd, ad = reference(t)
    rng = np.random.default_rng(seed)
    w = rng.normal(0.0, 1.0, (n, K)) * P["noise_v"]
    kp, kd = 0.06 * 150.0**2, 2 * 0.8 * 150.0 * 0.06  # PD poles near -150 rad/s for M = 0.06
    w_r = 2 * np.pi / PITCH_M
    u_hist = np.zeros((n, K))
    y_out = np.zeros((n, K))
    y = np.full(K, yd[0])
    v = np.zeros(K)
    y_prev = np.round(y / QUANTUM_M) * QUANTUM_M
    h = TS_S / SUBSTEPS
    cols = np.arange(K)
    delay_steps = P["delay_s"] / TS_S

    def accel(yy, vv, tt, uu, wk):
        ripple = sum(a * np.sin(k * w_r * yy) + b * np.cos(k * w_r * yy) for k, a, b in RIPPLE)
        drift = tt >= P["drift_t_s"]
        mass = P["M"] + np.where(drift, P["drift_dM"], 0.0)
        pos = vv > 0
        visc = (P["B"] + np.where(pos, P["asym_dB"], -P["asym_dB"])) * vv
        coul = (P["A_f"] + np.where(pos, P["asym_dA"], -P["asym_dA"])) * sf(vv)
        effect = (-P["pp_amp_v"] * np.sin(2 * np.pi * yy / P["pp_period_m"])
                  - P["tp_amp_v"] * np.sin(2 * np.pi * P["tp_freq_hz"] * tt)
                  - P["spring_v_per_m"] * (yy - P["spring_centre_m"])
                  - P["stribeck_v"] * sf(vv) * np.exp(-np.square(vv / P["stribeck_vs_mps"]))
                  - np.where(drift, P["drift_dd_v"], 0.0))
        return (uu - visc - coul - ripple + wk + effect) / mass

    for i in range(n):
        y_meas = np.round(y / QUANTUM_M) * QUANTUM_M
        y_out[i] = y_meas
        v_meas = (y_meas - y_prev) / TS_S
        y_prev = y_meas
        u = 0.06 * ad[i] + 0.25 * vd[i] + 0.06 * sf(vd[i]) + kp * (yd[i] - y_meas) + kd * (vd[i] - v_meas)
        u_hist[i] = u
        for j in range(SUBSTEPS):
            tt = t[i] + (j + 0.5) * h
            src = np.floor((i + (j + 0.5) / SUBSTEPS) - delay_steps).astype(int)
            uu = u_hist[np.clip(src, 0, i), cols]
            a1 = accel(y, v, tt - 0.5 * h, uu, w[i])
            ym, vm = y + 0.5 * h * v, v + 0.5 * h * a1
            a2 = accel(ym, vm, tt, uu, w[i])
            y, v = y + h * vm, v + h * a2
    return {"time_s": t, "position_m": y_out, "input_v": u_hist, "reference_m": np.repeat(yd[:, None], K, 1)}
