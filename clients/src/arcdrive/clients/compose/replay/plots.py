"""Overlay plots of a replay (matplotlib, Agg; imported only for ``--report``): the measured
traces with the twin's and the baseline's on top, and what each misses."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import measured_filtered
from .run import ReplayResult


def measured_filtered_of(result: ReplayResult) -> np.ndarray:
    """The measured position as the errors compare with it (the benchmark's filter)."""
    from arcdrive.clients.ident.recording import Recording
    return measured_filtered(Recording(result.time_s, result.measured_y_m, result.measured_u))


def write_plots(result: ReplayResult, out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result.time_s - result.time_s[0]
    tw, rg = result.twin_figures, result.rigid_figures
    twin_label = f"twin ({tw.input_relative_error:.2%} input, {tw.position_relative_error:.3%} position)"
    rigid_label = f"baseline ({rg.input_relative_error:.2%} input, {rg.position_relative_error:.3%} position)"
    paths = []

    fig, ax = plt.subplots(5, 1, figsize=(12, 15), sharex=True)
    y_f = measured_filtered_of(result)
    ax[0].plot(t, result.measured_y_m * 1e3, lw=0.8, label="measured")
    ax[0].plot(t, result.twin.y_m * 1e3, lw=0.8, ls="--", label=twin_label)
    ax[0].plot(t, result.rigid.y_m * 1e3, lw=0.8, ls=":", label=rigid_label)
    ax[0].set_ylabel("position (mm)")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(t, (result.rigid.y_m - y_f) * 1e6, lw=0.6, label="baseline − measured", alpha=0.8)
    ax[1].plot(t, (result.twin.y_m - y_f) * 1e6, lw=0.6, label="twin − measured")
    ax[1].set_ylabel("position missed (µm)")
    ax[1].legend(loc="upper right", fontsize=8)
    ax[2].plot(t, (result.reference_m - result.measured_y_m) * 1e6, lw=0.6, label="measured")
    ax[2].plot(t, (result.reference_m - result.twin.y_m) * 1e6, lw=0.6, ls="--", label="twin")
    ax[2].plot(t, (result.reference_m - result.rigid.y_m) * 1e6, lw=0.6, ls=":", label="baseline", alpha=0.7)
    ax[2].set_ylabel("tracking error y_d − y (µm)")
    ax[2].legend(loc="upper right", fontsize=8)
    ax[3].plot(t, result.measured_u, lw=0.6, label="measured")
    ax[3].plot(t, result.twin.u, lw=0.6, ls="--", label="twin")
    ax[3].plot(t, result.rigid.u, lw=0.6, ls=":", label="baseline")
    ax[3].set_ylabel("input (V)")
    ax[3].legend(loc="upper right", fontsize=8)
    ax[4].plot(t, result.measured_u - result.rigid.u, lw=0.5, label="measured − baseline", alpha=0.8)
    ax[4].plot(t, result.measured_u - result.twin.u, lw=0.5, label="measured − twin")
    ax[4].set_ylabel("input missed (V)")
    ax[4].set_xlabel("time from the recording's start (s)")
    ax[4].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"replay under {result.controller}")
    fig.tight_layout()
    paths.append(out / "replay_overlay.png")
    fig.savefig(paths[-1], dpi=90)
    plt.close(fig)

    # one second where the input changes most, sample by sample
    n = t.size
    w = max(10, int(round(1.0 / max(np.median(np.diff(t)), 1e-9))))
    if n > w:
        energy = np.convolve(np.abs(np.diff(result.measured_u, prepend=result.measured_u[0])), np.ones(w), "valid")
        i0 = int(np.argmax(energy))
        sl = slice(i0, i0 + w)
        fig, ax = plt.subplots(3, 1, figsize=(12, 10), sharex=True)
        ax[0].plot(t[sl], result.measured_u[sl], ".-", ms=2, lw=0.8, label="measured")
        ax[0].plot(t[sl], result.twin.u[sl], ".-", ms=2, lw=0.8, label="twin")
        ax[0].plot(t[sl], result.rigid.u[sl], ".-", ms=2, lw=0.8, label="baseline")
        ax[0].set_ylabel("input (V)")
        ax[0].legend(loc="upper right", fontsize=8)
        ax[1].plot(t[sl], (result.measured_u - result.rigid.u)[sl], lw=0.8, label="measured − baseline")
        ax[1].plot(t[sl], (result.measured_u - result.twin.u)[sl], lw=0.8, label="measured − twin")
        ax[1].set_ylabel("input missed (V)")
        ax[1].legend(loc="upper right", fontsize=8)
        ax[2].plot(t[sl], (result.reference_m - result.measured_y_m)[sl] * 1e6, lw=0.8, label="measured")
        ax[2].plot(t[sl], (result.reference_m - result.twin.y_m)[sl] * 1e6, lw=0.8, label="twin")
        ax[2].plot(t[sl], (result.reference_m - result.rigid.y_m)[sl] * 1e6, lw=0.6, label="baseline", alpha=0.5)
        ax[2].set_ylabel("tracking error y_d − y (µm)")
        ax[2].set_xlabel("time from the recording's start (s)")
        ax[2].legend(loc="upper right", fontsize=8)
        fig.suptitle("the busiest second of the input, sample by sample")
        fig.tight_layout()
        paths.append(out / "replay_zoom.png")
        fig.savefig(paths[-1], dpi=90)
        plt.close(fig)
    return paths
