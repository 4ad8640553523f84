"""Plain-text tables of experiment results beside the paper's figures."""
from __future__ import annotations

from arcdrive.clients.compose.scenarios import PAPER_TABLE1, PAPER_TEXT
from arcdrive.protocol.effects import kind_named, term_named, theta_unit

ROWS = (("e_M_um", "e_M (µm)"), ("e_F_um", "e_F (µm)"), ("L2e_um", "L2[e] (µm)"), ("L2u_V", "L2[u] (V)"),
        ("L2du_V", "L2[Δu] (V)"), ("c_u", "c_u"), ("e_rest_um", "e_rest (µm)"))


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "NO"
    if abs(value) < 1e-6:
        return "0"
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


def format_close_loop(result: dict) -> str:
    lines = ["effects found in the first run (from its telemetry only):"]
    if not result["effects"]:
        lines.append("  no significant unmodelled effect")
    for e in result["effects"]:
        params = ", ".join(f"{k}={_fmt(v) if isinstance(v, float) else v}" for k, v in e["params"].items()
                           if not isinstance(v, list))            # a map's lists are in --json
        lines.append(f"  {e['kind']}: {params}; explains {e['explained_fraction']:.1%}, p = {e['p_value']:.2g}")
    for a in result["added"]:
        unit = theta_unit(kind_named(a["kind"]), term_named(a["term"]))
        par = f" ({a['parameter']:.4g})" if a["parameter"] else ""
        lines.append(f"  added to the regressor: {a['kind']} {a['term']}{par} theta0 {a['theta0']:.4g} in "
                     f"[{a['theta_min']:.4g}, {a['theta_max']:.4g}] {unit}, rate {a['rate']:.4g}")
    for s in result["not_added"]:
        lines.append(f"  not added: {s}")
    lines += ["", f"{'index':<13}{'before':>10}{'after':>10}"]
    for key, label in ROWS[:-1]:
        lines.append(f"{label:<13}{_fmt(result['before'][key]):>10}{_fmt(result['after'][key]):>10}")
    lines.append(f"{'theta in box':<13}{_fmt(result['before']['theta_within_bounds']):>10}"
                 f"{_fmt(result['after']['theta_within_bounds']):>10}")
    return "\n".join(lines)
