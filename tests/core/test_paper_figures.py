"""The figures of ``arcdrive experiment paper --out DIR`` as a reader sees them: every panel
labelled in the units a person reads (µm, not um; t (s) under each bottom panel), and each
estimate drawn beside the twin's true value, as the README claims the weights converge to it."""
from __future__ import annotations

import re

import matplotlib.colors as mcolors
import numpy as np
import pytest

from arcdrive.clients.compose.paper import run_paper
from arcdrive.clients.compose.plots import estimates_figure, tracking_figure
from arcdrive.clients.compose.scenarios import paper_scenarios
from arcdrive.clients.compose.table import format_results
from arcdrive.clients.compose.truth import true_theta

BARE_UM = re.compile(r"\bum\b")


@pytest.fixture(scope="module")
def paper():
    return run_paper(2.0, ["sine_loaded"])


def test_tracking_figure_reads_in_um_against_time(paper):
    _, runs = paper
    fig = tracking_figure("sine_loaded", runs["sine_loaded"])
    axes = fig.axes
    assert axes[0].get_ylabel() == "y_d (mm)"
    assert [ax.get_ylabel() for ax in axes[1:]] == [f"{law} e (µm)" for law in runs["sine_loaded"]]
    assert axes[-1].get_xlabel() == "t (s)"
    # the error is drawn in µm: the plotted data is e_m × 1e6
    law, run = next(iter(runs["sine_loaded"].items()))
    assert np.allclose(axes[1].lines[0].get_ydata(), run.e_m * 1e6)


def test_each_estimate_is_drawn_with_its_bounds_and_the_true_value(paper):
    _, runs = paper
    truth = true_theta(paper_scenarios(2.0)["sine_loaded"].params)
    run = runs["sine_loaded"]["DCARC1"]
    fig = estimates_figure("sine_loaded", "DCARC1", run, truth)
    panels = [ax for ax in fig.axes if ax.get_visible() and ax.axison]
    assert len(panels) == len(run.theta_names)
    green = mcolors.to_rgba("g")
    for ax, (name, unit), lo, hi in zip(panels, run.theta_names, run.theta_min, run.theta_max):
        assert ax.get_ylabel().startswith(f"{name} (") and "^" not in ax.get_ylabel() and "*" not in ax.get_ylabel()
        levels = {float(line.get_ydata()[0]) for line in ax.lines[1:]}
        assert {lo, hi} <= levels, name
        if name in truth:
            true_lines = [line for line in ax.lines if mcolors.to_rgba(line.get_color()) == green]
            assert [float(line.get_ydata()[0]) for line in true_lines] == [truth[name]], name
    ripple = [n for n, _ in run.theta_names if n.startswith("A_r")]
    assert ripple and set(ripple) <= set(truth)  # the README's claim is about these
    bottom = panels[-2:]
    assert all(ax.get_xlabel() == "t (s)" for ax in bottom)
    assert all(t.get_visible() for ax in bottom for t in ax.get_xticklabels()[1:-1])


def test_the_printed_tables_say_um_as_µm(paper):
    results, _ = paper
    text = format_results(results)
    assert "µm" in text and not BARE_UM.search(text)
    from arcdrive.clients.compose.scenarios import PAPER_TEXT
    for note in PAPER_TEXT.values():
        assert not BARE_UM.search(note) and "+-" not in note, note
