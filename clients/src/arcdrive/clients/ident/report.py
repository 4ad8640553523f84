"""``--report DIR``: PNG plots of the residual before and after, and a Markdown summary.

The only module of the package that imports matplotlib (Agg backend); the core never does.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .result import AnalysisResult  # noqa: E402
from .text import format_report  # noqa: E402


def write_report(result: AnalysisResult, directory: str | Path) -> list[Path]:
    """Write residual_time.png, residual_position.png, spectra.png and summary.md; return their paths."""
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
    summary = format_report(result, markdown=True)
    summary += "\n![residual against time](residual_time.png)\n![residual against position](residual_position.png)\n![spectra](spectra.png)\n"
    (out / "summary.md").write_text(summary)
    written.append(out / "summary.md")
    return written
