"""``--report DIR``: PNG plots of the residual before and after, and a Markdown summary.

The only module of the package that imports matplotlib (Agg backend); the core never does.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .result import AnalysisResult  # noqa: E402
from .text import format_report  # noqa: E402


def write_report(result: AnalysisResult, directory: str | Path) -> list[Path]:
    """Write residual_time.png, residual_position.png, spectra.png, residual_map.png and
    summary.md; return their paths."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    prep, unit = result.prep, result.spec.input_unit
    written = []
    for name, x, label in (("residual_time.png", prep.t, "time (s)"), ("residual_position.png", prep.y, "position (m)")):
        fig, ax = plt.subplots(figsize=(9, 4))
        ax.plot(x, result.base.residual, ".", ms=1.5, label=f"base ({result.base.relative_error:.2%})")
        ax.plot(x, result.final.residual, ".", ms=1.5, label=f"with effects ({result.final.relative_error:.2%})")
        ax.set_xlabel(label), ax.set_ylabel(f"residual ({unit})"), ax.legend(markerscale=6)
        fig.tight_layout(), fig.savefig(out / name, dpi=110), plt.close(fig)
        written.append(out / name)
    fig, (ax_p, ax_t) = plt.subplots(2, 1, figsize=(9, 7))
    for which in ("base", "final"):
        pos, tim = result.spectra(which)
        ax_p.semilogx(pos.frequency[1:], pos.amplitude[1:], lw=0.8, label=which)
        ax_t.semilogx(tim.frequency[1:], tim.amplitude[1:], lw=0.8, label=which)
    ax_p.set_xlabel("spatial frequency (1/m)"), ax_p.set_ylabel(f"amplitude ({unit})"), ax_p.legend()
    ax_t.set_xlabel("frequency (Hz)"), ax_t.set_ylabel(f"amplitude ({unit})"), ax_t.legend()
    fig.tight_layout(), fig.savefig(out / "spectra.png", dpi=110), plt.close(fig)
    written.append(out / "spectra.png")
    written.append(_residual_map(result, out / "residual_map.png"))
    summary = format_report(result, markdown=True)
    summary += ("\n![residual against time](residual_time.png)\n![residual against position](residual_position.png)\n"
                "![spectra](spectra.png)\n![where the residual lives](residual_map.png)\n")
    (out / "summary.md").write_text(summary)
    written.append(out / "summary.md")
    return written


MAP_BINS = (40, 30)     # position × velocity cells of the heat map
MIN_SAMPLES = 3         # a cell with fewer samples is left blank


def _cells(y: np.ndarray, v: np.ndarray, r: np.ndarray, ye: np.ndarray, ve: np.ndarray) -> np.ndarray:
    """The mean residual in each (position, velocity) cell, nan where too few samples fall."""
    n, _, _ = np.histogram2d(y, v, (ye, ve))
    s, _, _ = np.histogram2d(y, v, (ye, ve), weights=r)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n >= MIN_SAMPLES, s / n, np.nan)


def _residual_map(result: AnalysisResult, path: Path) -> Path:
    """Heat maps of the mean residual over position and velocity (base, final) and, below, the
    rms residual in position bins against the floor."""
    prep, unit = result.prep, result.spec.input_unit
    y_mm, v = prep.y * 1e3, prep.v
    ye = np.linspace(np.percentile(y_mm, 0.5), np.percentile(y_mm, 99.5), MAP_BINS[0] + 1)
    ve = np.linspace(np.percentile(v, 0.5), np.percentile(v, 99.5), MAP_BINS[1] + 1)
    cells = [_cells(y_mm, v, fit.residual, ye, ve) for fit in (result.base, result.final)]
    lim = float(np.nanmax(np.abs(cells[0]))) if np.isfinite(cells[0]).any() else 1.0
    fig = plt.figure(figsize=(11, 7.5))
    grid = fig.add_gridspec(2, 2, height_ratios=(3, 2))
    for k, (name, c) in enumerate(zip(("base fit", "final fit"), cells)):
        ax = fig.add_subplot(grid[0, k])
        im = ax.pcolormesh(ye, ve, c.T, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="flat")
        ax.set_xlabel("position (mm)"), ax.set_ylabel("velocity (m/s)")
        ax.set_title(f"mean residual, {name}")
        fig.colorbar(im, ax=ax, label=f"residual ({unit})")
    ax = fig.add_subplot(grid[1, :])
    for fit, name, where in ((result.base, "base", result.where_base), (result.final, "final", result.where_final)):
        b = where.bins[0]
        ax.stairs(b.rms, b.edges * 1e3, label=f"{name} ({result.floor.ratio(fit.residual_rms):.3g} × floor)")
    ax.axhline(result.floor.rms, color="k", ls="--", lw=0.8, label="floor")
    region = result.where_final.region_m if not result.complete else None
    if region is not None:
        ax.axvspan(region[0] * 1e3, region[1] * 1e3, color="orange", alpha=0.2, label="unexplained residual")
    ax.set_xlabel("position (mm)"), ax.set_ylabel(f"rms residual ({unit})"), ax.legend(fontsize=8)
    fig.suptitle(result.where_final.sentence if not result.complete else "at the floor: " + result.where_base.sentence,
                 fontsize=9, wrap=True)
    fig.tight_layout(), fig.savefig(path, dpi=110), plt.close(fig)
    return path
