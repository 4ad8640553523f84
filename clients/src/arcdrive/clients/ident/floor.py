"""The residual floor: what the residual would be if the model were complete.

Three sources leave a residual that no model of the stage can explain:

1. *Position quantization* through the preparation. The encoder's quantum q (the smallest
   position step, when the positions lie on its grid) is white noise of variance q²/12 at the
   full rate; it passes the same Butterworth and central differences as the position, so the
   fitted model turns it into M ä_e + B v̇_e + F_c ΔS_f. The floor pushes one such noise,
   drawn with a fixed seed, through the very preparation (``Prepared.lowpass``, the central
   differences, the Coulomb shape, ``Prepared.decimate``) and weights it with the fitted θ.
2. *Noise at high frequencies*: whatever the residual holds in the top of the kept band
   (``BAND`` × the lower of the cutoff and the anti-alias edge), beyond what the quantization puts there, is taken as white noise
   on the input (a force noise, the loop's answer to the encoder, an amplifier's hiss) and
   carried over the whole band through the input's own filters. The median of the
   periodogram is used, so a narrow peak there (a ripple, a vibration) does not raise it.
3. *Input resolution*: an input on a grid of step Δu (a DAC) is white noise Δu²/12 at least;
   the white input noise of (2) is never taken below it.

floor² = quantization² + max(noise², resolution²). The ratio residual rms / floor says how far
a fit is from complete: about 1 when only these remain.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from .model import ModelSpec
from .preprocess import Prepared, central_differences
from .regress import coulomb_shape, rms

BAND = (0.5, 0.9)       # the high band, as fractions of the Butterworth cutoff
NEAR_FLOOR = 1.5        # a residual rms within this factor of the floor is "at the floor"
SEED = 20000            # the quantization and unit noises are drawn from this seed
GRID_CANDIDATES = 8      # the smallest distinct steps tried as the grid's
GRID_TOLERANCE = 0.01   # a step within this fraction of the quantum of a multiple of it is on the grid


@dataclass(frozen=True, slots=True)
class Floor:
    """The floor's parts, each an rms in the input unit on the decimated samples."""

    quantum_m: float            # the position grid's step (0: positions not on a grid)
    quantization_rms: float
    input_step: float           # the input grid's step (0: a continuous input)
    resolution_rms: float
    noise_rms: float            # white input noise seen in the high band
    band_hz: tuple[float, float]

    @property
    def rms(self) -> float:
        return float(np.hypot(self.quantization_rms, max(self.noise_rms, self.resolution_rms)))

    def ratio(self, residual_rms: float) -> float:
        """residual rms / floor (inf when the floor is 0)."""
        return residual_rms / self.rms if self.rms > 0 else float("inf")

    def near(self, residual_rms: float) -> bool:
        return self.ratio(residual_rms) <= NEAR_FLOOR

    def unexplained(self, residual_rms: float) -> float:
        """The share of the residual energy above the floor: 1 - floor² / rms²."""
        return max(0.0, 1.0 - (self.rms / residual_rms) ** 2) if residual_rms > 0 else 0.0

    def to_dict(self, residual_rms: float) -> dict[str, float | list[float]]:
        return {"rms": self.rms, "ratio": self.ratio(residual_rms),
                "unexplained_fraction": self.unexplained(residual_rms),
                "quantization_rms": self.quantization_rms, "quantum_m": self.quantum_m,
                "noise_rms": self.noise_rms, "input_step": self.input_step,
                "resolution_rms": self.resolution_rms, "band_hz": list(self.band_hz)}


def grid_step(x: np.ndarray) -> float:
    """The step of the grid the values of ``x`` lie on, or 0 when they lie on none: the
    largest of the smallest distinct steps of which 99 % of the steps are whole multiples (a
    few steps off the grid, a rounding in a file, do not hide it)."""
    steps = np.abs(np.diff(x))
    steps = steps[steps > 1e-12 * max(float(np.max(np.abs(x))), 1e-300)]
    if steps.size < 10:
        return 0.0
    for d in sorted(np.unique(steps)[:GRID_CANDIDATES], reverse=True):
        k = steps / d
        if np.mean(np.abs(k - np.round(k)) <= GRID_TOLERANCE) >= 0.99:
            return float(d)
    return 0.0


def quantization_residual(prep: Prepared, spec: ModelSpec, theta: dict[str, float],
                          quantum_m: float, rng: np.random.Generator) -> np.ndarray:
    """The residual a position noise of one quantum leaves after the fitted model (decimated)."""
    e = rng.uniform(-0.5 * quantum_m, 0.5 * quantum_m, prep.y_raw.size)
    v_e, a_e = central_differences(prep.lowpass(e), 1.0 / prep.fs_hz)
    r = np.zeros(prep.n)
    if "mass" in theta:
        r += theta["mass"] * prep.decimate(a_e)
    if "viscous" in theta:
        r += theta["viscous"] * prep.decimate(v_e)
    if "coulomb" in theta:
        ds = coulomb_shape(spec, prep.v_f + v_e) - coulomb_shape(spec, prep.v_f)
        r += theta["coulomb"] * prep.decimate(prep.lowpass(ds))
    return r


def band_level(x: np.ndarray, fs_hz: float, band_hz: tuple[float, float]) -> float:
    """The median periodogram level of ``x`` in ``band_hz`` (Welch, Hann)."""
    f, p = signal.welch(x, fs_hz, nperseg=min(1024, max(16, x.size // 8)))
    inside = (f >= band_hz[0]) & (f <= band_hz[1])
    return float(np.median(p[inside])) if inside.any() else 0.0


def estimate(prep: Prepared, spec: ModelSpec, theta: dict[str, float], residual: np.ndarray,
             input_full: np.ndarray) -> Floor:
    """The floor of the record prepared as ``prep``, with the model ``theta`` fitted to it and
    its ``residual``; ``input_full``: the input at the full rate, in the model's unit."""
    rng = np.random.default_rng(SEED)
    fs_d = prep.fs_decimated_hz
    edge = min(spec.cutoff_hz, 0.8 * 0.5 * fs_d)          # the kept band: cutoff or anti-alias edge
    band = (BAND[0] * edge, BAND[1] * edge)
    q = grid_step(prep.y_raw)
    r_q = quantization_residual(prep, spec, theta, q, rng) if q > 0 else np.zeros(prep.n)
    unit = prep.decimate(prep.lowpass(rng.standard_normal(prep.y_raw.size)))
    excess = max(0.0, band_level(residual, fs_d, band) - band_level(r_q, fs_d, band))
    level_unit = band_level(unit, fs_d, band)
    var_unit = float(np.mean(np.square(unit)))
    noise_var = excess / level_unit if level_unit > 0 else 0.0
    du = grid_step(input_full)
    return Floor(q, rms(r_q), du, float(np.sqrt(du * du / 12.0 * var_unit)),
                 float(np.sqrt(noise_var * var_unit)), (float(band[0]), float(band[1])))
