"""Inverse-dynamics data preparation, the standard IDIM-LS way.

1. position and input are low-passed by a zero-phase Butterworth (``sosfiltfilt``);
2. velocity and acceleration are central differences of the *filtered* position (a quantized
   position is never differenced raw);
3. ``edge_samples`` are dropped at each end, where the filters and differences are not valid;
4. with ``input.hold = "zoh"`` the input is moved half a sample later: a command held over a
   sample period acts, on average, at the middle of it (the zero-order hold's delay);
5. every regressor column and the input are decimated in parallel: a zero-phase 8th-order
   Chebyshev-I anti-alias filter (0.05 dB ripple, edge 0.8 of the new Nyquist, as MATLAB's and
   SciPy's ``decimate``) run at the full rate, then one sample in ``decimation`` is kept.

Every column carries the Butterworth once, as the input does: ÿ and ẏ through the filtered
position, a nonlinear column (S_f(ẏ), |ẏ|, a ripple of the raw position) by filtering it after
the nonlinearity, so both sides of ``u = Φ θ`` see the same filter even where the column
changes faster than the cutoff (a friction reversal, a fast ripple).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from arcdrive.protocol.errors import AnalysisError

from .model import ModelSpec
from .recording import Recording


@dataclass(frozen=True, slots=True)
class Prepared:
    """Full-rate filtered signals, the decimated samples, and the fit/held-out split."""

    fs_hz: float
    decimation: int
    t_full: np.ndarray
    y_raw: np.ndarray
    y_f: np.ndarray
    v_f: np.ndarray
    a_f: np.ndarray
    u_f: np.ndarray
    kept: np.ndarray  # full-rate indices of the decimated samples
    t: np.ndarray  # decimated time, s
    y: np.ndarray  # decimated position, m
    v: np.ndarray  # decimated velocity, m/s
    a: np.ndarray  # decimated acceleration, m/s²
    u: np.ndarray  # decimated input, model unit
    fit: np.ndarray  # bool over decimated samples: True in the fitting part
    sos_lowpass: np.ndarray
    sos_antialias: np.ndarray | None

    def lowpass(self, x_full: np.ndarray) -> np.ndarray:
        """The zero-phase Butterworth applied to position and input, at the full rate."""
        return signal.sosfiltfilt(self.sos_lowpass, x_full)

    def decimate(self, x_full: np.ndarray) -> np.ndarray:
        """Anti-alias (zero phase) a full-rate column and keep the decimated samples."""
        if self.sos_antialias is not None:
            x_full = signal.sosfiltfilt(self.sos_antialias, x_full)
        return x_full[self.kept]

    @property
    def n(self) -> int:
        return int(self.kept.size)

    @property
    def fs_decimated_hz(self) -> float:
        return self.fs_hz / self.decimation


def auto_decimation(fs_hz: float, cutoff_hz: float) -> int:
    """Keep about 2.5 samples per cutoff period: the anti-alias edge (0.8 Nyquist) sits at the cutoff."""
    return max(1, int(fs_hz // (2.5 * cutoff_hz)))


def antialias(q: int) -> np.ndarray | None:
    """The decimation filter, scaled to unit gain at DC.

    An even-order Chebyshev-I has a DC gain of -ripple dB (0.9943 here, 0.9886 run twice):
    harmless to a linear fit, but a position passed through it would be shrunk by 1.1 %, and
    so would every period found from it.
    """
    if q <= 1:
        return None
    sos = signal.cheby1(8, 0.05, 0.8 / q, output="sos")
    dc = np.prod(sos[:, :3].sum(axis=1) / sos[:, 3:].sum(axis=1))
    sos[0, :3] /= dc
    return sos


def central_differences(y: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and acceleration by central differences; the two end samples copy their neighbours."""
    v = np.empty_like(y)
    a = np.empty_like(y)
    v[1:-1] = (y[2:] - y[:-2]) / (2.0 * dt_s)
    a[1:-1] = (y[2:] - 2.0 * y[1:-1] + y[:-2]) / dt_s**2
    v[0], v[-1], a[0], a[-1] = v[1], v[-2], a[1], a[-2]
    return v, a


def prepare(rec: Recording, spec: ModelSpec) -> Prepared:
    """Filter, differentiate, trim, decimate and split a recording as ``spec`` says."""
    fs = rec.sample_rate_hz
    if spec.cutoff_hz >= 0.5 * fs:
        raise AnalysisError(f"filter.cutoff_hz = {spec.cutoff_hz:g} Hz is not below the Nyquist frequency {0.5 * fs:g} Hz of the data")
    q = spec.decimation or auto_decimation(fs, spec.cutoff_hz)
    edge = max(spec.edge_samples, 2)
    n_full = len(rec)
    kept = np.arange(edge, n_full - edge, q)
    if kept.size < 100:
        raise AnalysisError(f"{rec.source}: only {kept.size} samples remain after dropping {edge} at each edge and decimating by {q}; need 100")
    sos_lp = signal.butter(spec.filter_order, spec.cutoff_hz, fs=fs, output="sos")
    sos_aa = antialias(q)
    y_f = signal.sosfiltfilt(sos_lp, rec.position_m)
    u_f = signal.sosfiltfilt(sos_lp, rec.input * spec.input_gain)
    if spec.input_hold == "zoh":
        # a sample held for one period acts, on average, half a period after its time stamp
        u_f = np.interp(rec.time_s - 0.5 / fs, rec.time_s, u_f)
    v_f, a_f = central_differences(y_f, 1.0 / fs)
    proto = Prepared(fs, q, rec.time_s, rec.position_m, y_f, v_f, a_f, u_f, kept,
                     rec.time_s[kept], rec.position_m[kept], rec.position_m[kept], rec.position_m[kept],
                     rec.position_m[kept], np.ones(kept.size, bool), sos_lp, sos_aa)
    t = rec.time_s[kept]
    split = t[0] + (1.0 - spec.holdout_fraction) * (t[-1] - t[0])
    fit = t < split
    if fit.sum() < 50 or (~fit).sum() < 20:
        raise AnalysisError(f"{rec.source}: too few samples to split {1 - spec.holdout_fraction:.0%} / {spec.holdout_fraction:.0%} for fitting and holding out")
    return Prepared(fs, q, rec.time_s, rec.position_m, y_f, v_f, a_f, u_f, kept, t,
                    proto.decimate(y_f), proto.decimate(v_f), proto.decimate(a_f), proto.decimate(u_f),
                    fit, sos_lp, sos_aa)
