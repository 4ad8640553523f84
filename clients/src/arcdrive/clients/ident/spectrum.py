"""Spectra of a residual against position and against time.

Against position, the residual is averaged in uniform position bins (a trajectory passes each
position many times, at many speeds; what is periodic in position survives the average), empty
bins are interpolated, and the uniform sequence is Fourier transformed. Against time, the
decimated residual is uniform already. Both use a Hann window, zero padded 4×, and give the
one-sided amplitude, so a sinusoid of amplitude A shows a peak of about A.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal


@dataclass(frozen=True, slots=True)
class Spectrum:
    """Amplitude against frequency: cycles per metre (position) or hertz (time)."""

    frequency: np.ndarray
    amplitude: np.ndarray
    axis: str  # "position" (frequency in 1/m) or "time" (Hz)

    def peaks(self, k: int = 5, f_lo: float = 0.0, f_hi: float = np.inf) -> list[tuple[float, float]]:
        """The ``k`` highest local maxima in [f_lo, f_hi] as (frequency, amplitude), highest first."""
        freqs = top_peaks(self.frequency, self.amplitude, f_lo, f_hi, k)
        return [(float(f), float(np.interp(f, self.frequency, self.amplitude))) for f in freqs]


def position_grid(y_m: np.ndarray, r: np.ndarray, dx_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The residual averaged in position bins of ``dx_m``; empty bins interpolated."""
    lo = float(y_m.min())
    idx = np.floor((y_m - lo) / dx_m).astype(int)
    nb = int(idx.max()) + 1
    count = np.bincount(idx, minlength=nb)
    total = np.bincount(idx, weights=r, minlength=nb)
    centres = lo + (np.arange(nb) + 0.5) * dx_m
    full = count > 0
    values = np.interp(centres, centres[full], total[full] / count[full])
    return centres, values


def amplitude_spectrum(x: np.ndarray, step: float, pad: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum (Hann window, zero padded ``pad``×), frequency in 1/step unit."""
    x = x - x.mean()
    w = np.hanning(x.size)
    nfft = 1 << int(np.ceil(np.log2(pad * x.size)))
    amp = 2.0 * np.abs(np.fft.rfft(x * w, nfft)) / w.sum()
    return np.fft.rfftfreq(nfft, step), amp


def top_peaks(freq: np.ndarray, amp: np.ndarray, f_lo: float, f_hi: float, k: int) -> np.ndarray:
    band = (freq >= f_lo) & (freq <= f_hi)
    fb, ab = freq[band], amp[band]
    if fb.size < 3:
        return np.array([])
    peaks, _ = signal.find_peaks(ab)
    order = peaks[np.argsort(ab[peaks])[::-1]][:k]
    return fb[order]


def position_spectrum(y_m: np.ndarray, residual: np.ndarray, dx_m: float = 0.125e-3) -> Spectrum:
    """Residual spectrum against position, bins of ``dx_m`` (periods down to 4 dx)."""
    dx_m = max(dx_m, float(np.ptp(y_m)) / max(y_m.size, 1))
    centres, values = position_grid(y_m, residual, dx_m)
    f, a = amplitude_spectrum(values, dx_m)
    return Spectrum(f, a, "position")


def time_spectrum(residual: np.ndarray, fs_hz: float) -> Spectrum:
    """Residual spectrum against time for uniformly sampled ``residual``."""
    f, a = amplitude_spectrum(residual, 1.0 / fs_hz)
    return Spectrum(f, a, "time")
