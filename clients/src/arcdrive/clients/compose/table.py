"""Plain-text tables of experiment results beside the paper's figures."""
from __future__ import annotations

from arcdrive.clients.compose.scenarios import PAPER_TABLE1, PAPER_TEXT

ROWS = (("e_M_um", "e_M (um)"), ("e_F_um", "e_F (um)"), ("L2e_um", "L2[e] (um)"), ("L2u_V", "L2[u] (V)"),
        ("L2du_V", "L2[du] (V)"), ("c_u", "c_u"), ("e_rest_um", "e_rest (um)"))


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "NO"
    return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"


def format_results(results: dict) -> str:
    lines = []
    for name, by_law in results["scenarios"].items():
        laws = list(by_law)
        paper = PAPER_TABLE1 if name == "sine_loaded" else {}
        lines.append(f"== {name}" + (f"   (paper: {PAPER_TEXT[name]})" if name in PAPER_TEXT else ""))
        header = f"{'index':<13}" + "".join(
            f"{law:>10}" + (f"{'paper':>8}" if paper else "") for law in laws)
        lines.append(header)
        for key, label in ROWS:
            row = f"{label:<13}"
            for law in laws:
                row += f"{_fmt(by_law[law].get(key)):>10}"
                if paper:
                    row += f"{_fmt(paper[law].get(key)):>8}"
            lines.append(row)
        row = f"{'theta in box':<13}" + "".join(
            f"{_fmt(by_law[law]['theta_within_bounds']):>10}" + ("        " if paper else "") for law in laws)
        lines.append(row)
        lines.append("")
    return "\n".join(lines)
