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

Samples the dynamic fit must not see are left out of the decimated set (the filters still run
over them, at the full rate): *rest*, stretches of at least ``REST_MIN_S`` where the position
moves by no more than ``REST_STEPS`` encoder quanta within ``REST_WINDOW_S`` (a stage held by
stiction or by the loop says nothing about mass or friction, and would pull the offset and a
drift towards the holding force); *stops* shorter than that, where the reading stays the
same for at least ``STOP_MIN_CUTOFFS`` / cutoff (the start from rest, a stop before the end, a
stick longer than the filter resolves: a shorter stillness, a reversal, passes the filter as a
zero crossing), or up to the record's first or last sample (a stillness the record cuts, of
any length: what is seen of it is a lower bound), with ``STOP_REACH_CUTOFFS`` / cutoff either
side: while stuck the friction is whatever the applied force is (up to f_s, eq. (3)), which no
function of ẏ holds, and the Butterworth spreads that force over its reach (99 % of its
impulse response lies within 1.8 / cutoff); and the neighbourhood of skipped cycles longer
than two (filled by ``recording.from_arrays``). The fitting and held-out parts split the samples kept.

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


REST_WINDOW_S = 0.05   # window over which a resting position stays within REST_STEPS quanta
REST_STEPS = 3         # quanta: a loop holding position dithers by one or two
REST_MIN_S = 0.2       # shorter stillness (a reversal, a stick-slip) stays in the fit
STOP_MIN_CUTOFFS = 1.0    # a reading unchanged for this many cutoff periods is a stop
STOP_REACH_CUTOFFS = 2.0  # left out with this many cutoff periods either side (the filter's reach)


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
    rest_s: float = 0.0  # time at rest left out of the fit
    filled: int = 0  # skipped cycles that were filled
    notes: tuple[str, ...] = ()  # what the reader of the result should know (rest, gaps)
    # the same preparation with the reference in place of the measured position (same input,
    # samples and split): columns along it are free of the encoder's noise and of the loop's
    # answer to it, the instruments of ``regress.Design.Z``; None without a reference column
    reference: "Prepared | None" = None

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


def rest_mask(y: np.ndarray, fs_hz: float) -> np.ndarray:
    """True on the samples of rest stretches (see the module docstring)."""
    from numpy.lib.stride_tricks import sliding_window_view

    n = y.size
    w = max(3, int(round(REST_WINDOW_S * fs_hz)))
    steps = np.abs(np.diff(y))
    steps = steps[steps > 0]
    if n <= w or steps.size == 0:           # a position that never changes tells nothing
        return np.zeros(n, bool)
    quantum = float(np.percentile(steps, 5))
    win = sliding_window_view(y, w)
    still = (win.max(axis=1) - win.min(axis=1)) <= REST_STEPS * quantum * (1 + 1e-9)
    cover = np.zeros(n + 1, int)                  # sample i is at rest if a still window holds it
    np.add.at(cover, np.flatnonzero(still), 1)
    np.add.at(cover, np.flatnonzero(still) + w, -1)
    rest = np.cumsum(cover[:-1]) > 0
    return _long_runs(rest, int(round(REST_MIN_S * fs_hz)))


def stop_mask(y: np.ndarray, fs_hz: float, cutoff_hz: float, rest: np.ndarray) -> tuple[np.ndarray, int]:
    """True within the reach of the stops outside ``rest`` (see the module docstring), and how
    many stops there are."""
    out, count = np.zeros(y.size, bool), 0
    same = np.r_[False, y[1:] == y[:-1]]           # sample i reads what sample i - 1 read
    if same[1:].all():                              # a position that never changes tells nothing
        return out, count
    still = _long_runs(same, int(np.ceil(STOP_MIN_CUTOFFS * fs_hz / cutoff_hz)) - 1)
    edges = np.flatnonzero(np.diff(np.r_[0, same.astype(int), 0]))
    if edges.size and edges[-1] == y.size:          # a run the record's end cuts: a stop of any length
        still[edges[-2]:] = True
    if y.size > 1 and same[1]:                      # likewise one the record's start cuts
        still[1:edges[1]] = True
    edges = np.flatnonzero(np.diff(np.r_[0, still.astype(int), 0]))
    reach = int(np.ceil(STOP_REACH_CUTOFFS * fs_hz / cutoff_hz))
    for a, b in zip(edges[::2], edges[1::2]):
        a -= 1                                   # the first sample of the run reads it too
        if not rest[a:b].any():
            out[max(a - reach, 0):b + reach] = True
            count += 1
    return out, count


def _long_runs(mask: np.ndarray, min_len: int) -> np.ndarray:
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    out = np.zeros(mask.size, bool)
    for a, b in zip(edges[::2], edges[1::2]):
        if b - a >= min_len:
            out[a:b] = True
    return out


def _near_gaps(filled: np.ndarray | None, reach: int) -> np.ndarray:
    """Samples within ``reach`` of a run of more than two filled (skipped) cycles."""
    if filled is None or not filled.any():
        return np.zeros(0 if filled is None else filled.size, bool)
    runs = _long_runs(filled, 3)
    if not runs.any():
        return runs
    kernel = np.ones(2 * reach + 1)
    return np.convolve(runs.astype(float), kernel, mode="same") > 0


def prepare(rec: Recording, spec: ModelSpec) -> Prepared:
    """Filter, differentiate, trim, decimate and split a recording as ``spec`` says."""
    fs = rec.sample_rate_hz
    if spec.cutoff_hz >= 0.5 * fs:
        raise AnalysisError(f"filter.cutoff_hz = {spec.cutoff_hz:g} Hz is not below the Nyquist frequency {0.5 * fs:g} Hz of the data")
    if not np.ptp(rec.position_m) > 0:
        raise AnalysisError(f"{rec.source}: the position is {rec.position_m[0]:g} m in every "
                            "sample: the stage never moved, so there is nothing to identify "
                            "(record while a trajectory runs: `arcdrive move ... --enable`)")
    q = spec.decimation or auto_decimation(fs, spec.cutoff_hz)
    edge = max(spec.edge_samples, 2)
    n_full = len(rec)
    kept = np.arange(edge, n_full - edge, q)
    rest = rest_mask(rec.position_m, fs)
    stops, n_stops = stop_mask(rec.position_m, fs, spec.cutoff_hz, rest)
    left_out = rest | stops
    gaps = _near_gaps(rec.filled, int(np.ceil(fs / spec.cutoff_hz)))
    if gaps.size:
        left_out |= gaps
    notes = []
    rest_s = float(rest[kept].sum() * q / fs)
    if rest_s > 0:
        notes.append(f"{rest_s:.3g} s at rest ({rest_s * fs / n_full:.0%} of the record) left out "
                     "of the fit: position still within 3 encoder quanta for 0.2 s or more")
    n_stuck = int((stops[kept] & ~rest[kept]).sum())
    if n_stuck:
        notes.append(f"{n_stuck} samples ({n_stuck * q / fs:.3g} s) within {STOP_REACH_CUTOFFS / spec.cutoff_hz * 1e3:.3g} ms "
                     f"of {n_stops} stop{'s' if n_stops > 1 else ''} left out of the fit: the reading unchanged for "
                     f"{STOP_MIN_CUTOFFS / spec.cutoff_hz * 1e3:.3g} ms or more, or up to the record's start or end "
                     "(stuck: the friction is the applied force, which no function of the velocity gives)")
    moving_t = rec.time_s[kept][~(rest | stops)[kept]]
    split_t = rec.time_s[0] + (1.0 - spec.holdout_fraction) * (rec.time_s[-1] - rec.time_s[0])
    if moving_t.size and not np.any(moving_t >= split_t):
        notes.append(f"the last {spec.holdout_fraction:.0%} of the record holds no motion; the "
                     f"held-out part is the last {spec.holdout_fraction:.0%} of the motion instead")
    n_filled = 0 if rec.filled is None else int(rec.filled.sum())
    if n_filled:
        notes.append(f"{n_filled} skipped cycles filled (position interpolated, input held); "
                     f"{int(gaps[kept].sum()) if gaps.size else 0} decimated samples near gaps "
                     "of more than two left out")
    near_gap_s = float((gaps[kept] & ~rest[kept]).sum() * q / fs) if gaps.size else 0.0
    kept = kept[~left_out[kept]]
    if kept.size < 100:
        raise AnalysisError(f"{rec.source}: only {kept.size} samples remain after dropping {edge} at each edge, "
                            f"{rest_s:.3g} s at rest, {near_gap_s:.3g} s more near runs of more than two "
                            f"skipped or stale cycles ({n_filled} cycles filled) and decimating by {q}; "
                            "need 100 (does the stage move? does the drive answer every cycle?)")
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
    if not notes:                        # uniform and moving throughout: split by time
        fit = t < t[0] + (1.0 - spec.holdout_fraction) * (t[-1] - t[0])
    else:                                # samples left out: split the samples kept
        fit = np.arange(t.size) < round((1.0 - spec.holdout_fraction) * t.size)
    if fit.sum() < 50 or (~fit).sum() < 20:
        raise AnalysisError(f"{rec.source}: too few samples to split {1 - spec.holdout_fraction:.0%} / {spec.holdout_fraction:.0%} for fitting and holding out")
    u = proto.decimate(u_f)
    reference = None
    if rec.reference_m is not None:
        r_f = signal.sosfiltfilt(sos_lp, rec.reference_m)
        rv_f, ra_f = central_differences(r_f, 1.0 / fs)
        reference = Prepared(fs, q, rec.time_s, rec.reference_m, r_f, rv_f, ra_f, u_f, kept, t,
                             proto.decimate(r_f), proto.decimate(rv_f), proto.decimate(ra_f), u,
                             fit, sos_lp, sos_aa)
    return Prepared(fs, q, rec.time_s, rec.position_m, y_f, v_f, a_f, u_f, kept, t,
                    proto.decimate(y_f), proto.decimate(v_f), proto.decimate(a_f), u,
                    fit, sos_lp, sos_aa, rest_s, n_filled, tuple(notes), reference)
