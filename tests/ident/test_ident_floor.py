"""The residual floor (``ident.floor``): what a complete model leaves, against a hand
calculation on a record whose residual is pure quantization, and on clean records."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from arcdrive.clients.ident import ModelSpec, analyze, from_arrays
from arcdrive.clients.ident.floor import grid_step
from arcdrive.clients.ident.preprocess import antialias
from arcdrive.clients.ident.text import format_report

FS_HZ, Q_M, M, B = 2500.0, 1e-6, 0.06, 0.25


def quantized_record():
    """y = 50 mm sin(2π 0.7 t) + 20 mm sin(2π 1.9 t), u = M ÿ + B ẏ exactly, y quantized to
    1 µm: the model (eq. (7)) is complete, so its residual is the quantization alone."""
    t = np.arange(int(20 * FS_HZ)) / FS_HZ
    w1, w2 = 2 * np.pi * 0.7, 2 * np.pi * 1.9
    y = 0.05 * np.sin(w1 * t) + 0.02 * np.sin(w2 * t)
    v = 0.05 * w1 * np.cos(w1 * t) + 0.02 * w2 * np.cos(w2 * t)
    a = -0.05 * w1**2 * np.sin(w1 * t) - 0.02 * w2**2 * np.sin(w2 * t)
    return from_arrays(t, np.round(y / Q_M) * Q_M, M * a + B * v, None, "quantized")


def hand_rms(cutoff_hz=100.0, order=4, q=10):
    """White noise q²/12 through the zero-phase Butterworth and the zero-phase anti-alias filter
    (power |H|⁴ each), the central differences D_v = sin(ωT)/T, D_a = (2 cos ωT − 2)/T² (D_a
    real, D_v imaginary, so no cross term): var = q²/12 · (2/fs) ∫₀^{fs/2} (M² D_a² + B² D_v²) |H_b|⁴ |H_c|⁴ df."""
    f = np.linspace(0.0, FS_HZ / 2, 200001)
    wt = 2 * np.pi * f / FS_HZ
    _, hb = signal.sosfreqz(signal.butter(order, cutoff_hz, fs=FS_HZ, output="sos"), worN=f, fs=FS_HZ)
    _, hc = signal.sosfreqz(antialias(q), worN=f, fs=FS_HZ)
    T = 1.0 / FS_HZ
    g = (M * (2 * np.cos(wt) - 2) / T**2) ** 2 + (B * np.sin(wt) / T) ** 2
    g *= np.abs(hb) ** 4 * np.abs(hc) ** 4
    return float(np.sqrt(Q_M**2 / 12 * 2 / FS_HZ * np.trapezoid(g, f)))


def test_the_floor_of_a_purely_quantized_record_is_the_hand_calculation():
    # 1 s dropped at each end: the record starts and ends moving, where the zero-phase filters'
    # padding leaves transients in ÿ that are not quantization (5 × the floor with 50 samples)
    result = analyze(quantized_record(), ModelSpec(edge_samples=2500))
    hand = hand_rms()
    assert hand == pytest.approx(6.9e-4, rel=0.05)            # the figure the formula gives
    fl = result.floor
    assert fl.quantum_m == pytest.approx(Q_M, rel=1e-6)
    assert fl.quantization_rms == pytest.approx(hand, rel=0.05)
    assert fl.rms == pytest.approx(hand, rel=0.10)              # little noise seen beyond it
    assert result.final.residual_rms == pytest.approx(hand, rel=0.10)
    assert 0.9 <= fl.ratio(result.final.residual_rms) <= 1.1
    assert result.complete
    doc = result.to_dict()["floor"]
    assert doc["ratio"] == pytest.approx(fl.ratio(result.final.residual_rms))
    assert "the model explains all but the floor" in format_report(result).splitlines()[1]


def test_the_floor_of_an_exact_record_is_only_the_noise_it_holds():
    rec = quantized_record()
    exact = from_arrays(rec.time_s, rec.position_m + 0.3e-6 * np.sin(rec.time_s * 1e3), rec.input, None)
    assert grid_step(exact.position_m) == 0.0                   # off the grid: no quantum
    assert grid_step(rec.position_m) == pytest.approx(Q_M)
    assert grid_step(np.round(np.linspace(0, 5, 1000) / 0.01) * 0.01) == pytest.approx(0.01)


@pytest.mark.parametrize("case", ["clean-a", "clean-b"])
def test_clean_records_sit_at_their_floor(analysed, case):
    result = analysed(case)
    ratio = result.floor.ratio(result.final.residual_rms)
    assert 0.85 <= ratio <= 1.2, ratio
    assert result.complete


def test_a_record_with_an_effect_the_search_lacks_never_reads_complete(simulated):
    spec = ModelSpec(search=("time_periodic",))                 # the ripple is not searched
    result = analyze(simulated["ripple-13.3mm"], spec)
    assert not result.complete and result.floor.ratio(result.final.residual_rms) > 3
    text = format_report(result)
    assert "no significant unmodelled effect" not in text
    assert "unexplained" in text.splitlines()[1]
    assert result.to_dict()["floor"]["unexplained_fraction"] > 0.8
