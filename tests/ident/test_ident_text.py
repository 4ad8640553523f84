"""The readable report as a person reads it: each effect is one bullet whose 'explains' line
continues it (in Markdown, not an empty bullet of its own), and amplitudes carry the input's
unit."""
import re

from arcdrive.clients.ident.text import format_report


def test_summary_md_continues_each_effects_bullet_and_gives_amplitudes_a_unit(analysed):
    result = analysed("ripple-13.3mm")
    md = format_report(result, markdown=True).splitlines()
    effect = next(i for i, ln in enumerate(md) if ln.startswith("- position_periodic:"))
    assert re.search(r"amplitude = [0-9.e-]+ V\b", md[effect]), md[effect]
    assert md[effect + 1].startswith("  explains ") and not md[effect + 1].lstrip().startswith("-")
    assert not any(re.fullmatch(r"-\s*", ln) or ln.startswith("-   ") for ln in md)
    peaks = next(ln for ln in md if "residual peaks against position" in ln)
    assert re.search(r"mm \([0-9.e-]+ V\)", peaks), peaks
    text = format_report(result).splitlines()      # the terminal's: the same line indented
    assert text[text.index(md[effect].replace("- ", "  ", 1)) + 1].startswith("    explains ")
