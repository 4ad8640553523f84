"""PNG plots of experiment runs: tracking errors (as the paper's Figs. 3-7) and estimates."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from arcdrive.clients.compose.simulate import Run  # noqa: E402
from arcdrive.clients.units import unit_text  # noqa: E402


def plot_tracking(name: str, runs: dict[str, Run], out_dir: Path) -> Path:
    path = out_dir / f"{name}_tracking.png"
    _save(tracking_figure(name, runs), path, dpi=110)
    return path


def tracking_figure(name: str, runs: dict[str, Run]):
    """y_d above each law's tracking error e in µm, against t (as the paper's Figs. 3-7)."""
    fig, axes = plt.subplots(len(runs) + 1, 1, figsize=(9, 2.2 * (len(runs) + 1)), sharex=True)
    first = next(iter(runs.values()))
    axes[0].plot(first.t_s, first.y_d_m * 1e3, "k", lw=0.8)
    axes[0].set_ylabel("y_d (mm)")
    axes[0].set_title(f"{name}: tracking error")
    for ax, (law, run) in zip(axes[1:], runs.items()):
        ax.plot(run.t_s, run.e_m * 1e6, lw=0.6)
        ax.set_ylabel(f"{law} e (µm)")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


def _save(fig, path: Path, dpi: int) -> None:
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def plot_estimates(name: str, law: str, run: Run, out_dir: Path,
                   truth: dict[str, float] | None = None) -> Path | None:
    """Each θ̂_i against time, with its projection bounds and the twin's true value."""
    if run.theta is None:
        return None
    path = out_dir / f"{name}_{law}_estimates.png"
    _save(estimates_figure(name, law, run, truth), path, dpi=100)
    return path


def estimates_figure(name: str, law: str, run: Run, truth: dict[str, float] | None = None):
    n = run.theta.shape[1]
    cols = 2
    rows = (n + 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(10, 1.8 * rows), sharex=True)
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.axis("off")
            continue
        label, unit = run.theta_names[i]
        ax.plot(run.t_s, run.theta[:, i], lw=0.8)
        ax.axhline(run.theta_min[i], color="r", ls="--", lw=0.6)
        ax.axhline(run.theta_max[i], color="r", ls="--", lw=0.6)
        if truth and label in truth:
            ax.axhline(truth[label], color="g", lw=0.9)
        ax.set_ylabel(f"{label} ({unit_text(unit)})", fontsize=7)
        ax.tick_params(labelsize=7)
        if i >= n - cols:
            ax.set_xlabel("t (s)", fontsize=7)
            ax.xaxis.set_tick_params(labelbottom=True)
    fig.suptitle(f"{name}: {law} parameter estimates (red dashed: projection bounds, eq. 34; "
                 "green: the twin's true value)", fontsize=9)
    fig.tight_layout()
    return fig


def write_plots(runs: dict[str, dict[str, Run]], out_dir: Path,
                truths: dict[str, dict[str, float]] | None = None) -> list[Path]:
    """``truths``: per scenario, θ of its stage by name (``compose.truth.true_theta``)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, by_law in runs.items():
        paths.append(plot_tracking(name, by_law, out_dir))
        for law, run in by_law.items():
            p = plot_estimates(name, law, run, out_dir, (truths or {}).get(name))
            if p is not None:
                paths.append(p)
    return paths
