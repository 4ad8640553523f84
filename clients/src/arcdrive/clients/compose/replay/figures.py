"""How well a replay predicts the recording: the EMPS benchmark's relative errors, and the
tracking error of the closed loop.

As the benchmark's reference simulation script computes them (Janot, Gautier & Brunot 2019):
the measured position through a zero-phase 4th-order Butterworth at 100 Hz, the first
``EDGE_SAMPLES`` - 1 samples dropped (the script keeps samples 50 … N, 1-based), and

    position_relative_error = ‖q_f − q_sim‖ / ‖q_f‖,   input_relative_error = ‖u − u_sim‖ / ‖u‖

as fractions (the script prints 100 × them, in %). The tracking error e = y_d − y of the
twin against the recorded one: Pearson correlation and L2[e] = rms e (Sec. 5.2), same samples.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import signal

from arcdrive.clients.ident.recording import Recording

EDGE_SAMPLES = 50
CUTOFF_HZ = 100.0
ORDER = 4


@dataclass(frozen=True, slots=True)
class Figures:
    position_relative_error: float
    input_relative_error: float
    tracking_error_correlation: float | None   # None without a reference
    L2e_recorded_um: float | None
    L2e_replayed_um: float | None

    def as_dict(self) -> dict:
        return asdict(self)


def measured_filtered(rec: Recording) -> np.ndarray:
    """The measured position as the benchmark filters it (zero phase, 4th order, 100 Hz)."""
    cutoff = min(CUTOFF_HZ, 0.45 * rec.sample_rate_hz)
    b, a = signal.butter(ORDER, cutoff, fs=rec.sample_rate_hz)
    return signal.filtfilt(b, a, rec.position_m)


def relative_error(measured: np.ndarray, simulated: np.ndarray) -> float:
    keep = slice(EDGE_SAMPLES - 1, None)
    return float(np.linalg.norm(measured[keep] - simulated[keep]) / np.linalg.norm(measured[keep]))


def figures(rec: Recording, y_f: np.ndarray, y_sim: np.ndarray, u_sim: np.ndarray) -> Figures:
    corr = l2_rec = l2_sim = None
    if rec.reference_m is not None:
        keep = slice(EDGE_SAMPLES - 1, None)
        e_rec = (rec.reference_m - rec.position_m)[keep]
        e_sim = (rec.reference_m - y_sim)[keep]
        corr = float(np.corrcoef(e_rec, e_sim)[0, 1]) if np.std(e_rec) > 0 and np.std(e_sim) > 0 else float("nan")
        l2_rec = float(np.sqrt(np.mean(e_rec ** 2)) * 1e6)
        l2_sim = float(np.sqrt(np.mean(e_sim ** 2)) * 1e6)
    return Figures(relative_error(y_f, y_sim), relative_error(rec.input, u_sim), corr, l2_rec, l2_sim)
