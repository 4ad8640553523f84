"""The demo's story as text: what the analyzer found in run 1, what the law was given, and
the tracking indices of both runs side by side (the per-run summary is ``table.format_demo``)."""
from __future__ import annotations

from arcdrive.clients.compose.table import ROWS, _fmt

PARAMS = {"position_periodic": ("period_m", 1e3, "mm"), "time_periodic": ("frequency_hz", 1.0, "Hz"),
          "position_spring": ("stiffness_per_m", 1.0, "V/m"), "stribeck": ("velocity_scale_m_s", 1e3, "mm/s"),
          "input_delay": ("delay_s", 1e3, "ms"), "parameter_drift": ("time_s", 1.0, "s")}


def effect_line(e: dict) -> str:
    key = PARAMS.get(e["kind"])
    par = f" {key[0].rsplit('_', 1)[0]} {e['params'][key[0]] * key[1]:.4g} {key[2]}" if key else ""
    amp = f", amplitude {e['params']['amplitude'] * 1e3:.3g} mV" if "amplitude" in e["params"] else ""
    return f"  {e['kind']}{par}{amp}: explains {e['explained_fraction']:.0%} of the residual"


def format_story(result: dict) -> str:
    story = result["story"]
    lines = ["", "run 1 analyzed (the recording alone): "
             + (f"{len(story['effects'])} effect(s) the law's model lacks" if story["effects"]
                else "nothing the law's model lacks")]
    lines += [effect_line(e) for e in story["effects"]]
    lines += [f"  not added: {why}" for why in story["not_law_columns"]]
    lines.append(f"law augmented: {len(story['law_extensions'])} column(s), active after run 2: "
                 f"{story['active_after']}, kept in {story['extensions_file']}")
    before, after = story["before"], story["after"]
    lines += ["", f"{'index':<13}" + "".join(f"{h:>12}" for h in ("sine run 1", "sine run 2",
                                                                   "p2p run 1", "p2p run 2"))]
    for key, label in ROWS:
        cells = [r[seg][key] if r[seg] else None for seg in ("sine", "p2p") for r in (before, after)]
        lines.append(f"{label:<13}" + "".join(f"{_fmt(c) if c is not None else '-':>12}" for c in cells))
    lines += [f"run 1: {before['telemetry_file']}, run 2: {after['telemetry_file']}",
              f"analysis: {story['analysis_file']} (arcdrive augment reads it)" if
              story["analysis_file"] else "analysis: none written (run 1 was not analyzed)"]
    return "\n".join(lines)
