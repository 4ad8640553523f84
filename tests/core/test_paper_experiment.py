"""The paper's comparisons on the twin, checked against the acceptance figures and
against every figure the README's tables state, at the precision they are stated."""
import json
import re
from pathlib import Path

import numpy as np
import pytest

from arcdrive.clients.cli import main
from arcdrive.clients.compose.paper import run_paper
from arcdrive.clients.compose.simulate import run_closed_loop
from arcdrive.service.law import Controller, Dcarc, DcarcConfig
from arcdrive.service.law import dcarc as dcarc_module
from arcdrive.service.law.dcarc import THETA_MAX
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage, StageParams

README = Path(__file__).resolve().parents[2] / "BENCHMARKS.md"   # where the tables stand
TWIN_RIPPLE_V = np.array([0.025, -0.010, 0.012, 0.008, -0.006, 0.004])   # StageParams' default
T = 0.4e-3


@pytest.fixture(scope="module")
def paper():
    return run_paper()


@pytest.fixture(scope="module")
def results(paper):
    return paper[0]["scenarios"]


def _l2(results, scenario, law):
    return results[scenario][law]["L2e_um"]


def test_sine_loaded_ranks_and_figures(results):
    r = results["sine_loaded"]
    assert _l2(results, "sine_loaded", "DCARC1") < _l2(results, "sine_loaded", "DCARC2") < _l2(results, "sine_loaded", "PID")
    assert r["DCARC1"]["L2e_um"] <= 1.10                     # the paper's DCARC1 figure
    assert r["PID"]["L2e_um"] >= 3 * r["DCARC1"]["L2e_um"]
    assert r["DCARC1"]["e_M_um"] <= 10.0


def test_sine_unloaded(results):
    assert _l2(results, "sine_unloaded", "DCARC1") <= 1.5


def test_p2p_slow_ripple_compensation_helps(results):
    assert _l2(results, "p2p_slow", "DCARC1") < _l2(results, "p2p_slow", "DCARC2")


def test_p2p_fast_dcarc_beats_pid_and_holds_at_rest(results):
    pid = _l2(results, "p2p_fast", "PID")
    for law in ("DCARC1", "DCARC2"):
        assert _l2(results, "p2p_fast", law) <= pid / 3
        assert results["p2p_fast"][law]["e_rest_um"] <= 2.0


def test_estimates_stay_in_the_box_in_every_run(results):
    for scenario in results.values():
        for law in ("DCARC1", "DCARC2"):
            assert scenario[law]["theta_within_bounds"] is True
        assert scenario["PID"]["theta_within_bounds"] is None


def test_cli_json_and_plots(tmp_path, capsys):
    rc = main(["experiment", "paper", "--json", "--scenario", "p2p_fast", "--out", str(tmp_path)])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    row = out["scenarios"]["p2p_fast"]["DCARC1"]
    assert set(row) >= {"e_M_um", "e_F_um", "L2e_um", "L2u_V", "L2du_V", "c_u", "e_rest_um", "theta_within_bounds"}
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert "p2p_fast_tracking.png" in pngs and "p2p_fast_DCARC1_estimates.png" in pngs
    assert all((tmp_path / p).stat().st_size > 10_000 for p in pngs)


def test_the_ranking_holds_in_every_scenario(results):
    """README: "the ranking of the paper holds everywhere (DCARC1 < DCARC2 < PID)"."""
    for name, r in results.items():
        assert r["DCARC1"]["L2e_um"] < r["DCARC2"]["L2e_um"] < r["PID"]["L2e_um"], name


def _cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _readme_tables():
    """{(scenario, law): {index: stated text}} from the README's two tables of the experiment."""
    text = README.read_text().split("## The paper's experiments: `arcdrive experiment paper`", 1)[1]
    text = text.split("\n## ", 1)[0]
    text = text.split("### Choices the paper leaves open", 1)[0]
    stated, keys = {}, {"e_M (µm)": "e_M_um", "e_F (µm)": "e_F_um", "L2[e] (µm)": "L2e_um",
                        "L2[u] (V)": "L2u_V", "L2[Δu] (V)": "L2du_V", "c_u": "c_u"}
    lines = [ln for ln in text.splitlines() if ln.startswith("|") and "---" not in ln]
    head = _cells(lines[0])                   # | sine_loaded | PID | paper | DCARC1 | paper | ...
    for ln in lines[1:7]:
        cells = _cells(ln)
        for law, value in zip(head[1::2], cells[1::2]):
            stated.setdefault((head[0], law), {})[keys[cells[0]]] = value.strip("*")
    for ln in lines[8:]:                      # | sine_unloaded | 1.48 | 0.516 | 0.952 | – |
        cells = _cells(ln)
        for law, value in zip(("PID", "DCARC1", "DCARC2"), cells[1:4]):
            stated.setdefault((cells[0], law), {})["L2e_um"] = value
        rest = re.match(r"([0-9.]+)(?: \(PID ([0-9.]+)\))?", cells[4])
        if rest:
            stated[(cells[0], "DCARC1")]["e_rest_um"] = rest.group(1)
            if rest.group(2):
                stated[(cells[0], "PID")]["e_rest_um"] = rest.group(2)
    return stated


def test_every_figure_of_the_readme_tables_at_the_precision_it_is_stated(results):
    """A figure printed with d decimals holds to half a unit of its last digit."""
    stated = _readme_tables()
    assert len(stated) == 12 and sum(len(v) for v in stated.values()) == 18 + 9 + 3
    for (scenario, law), figures in stated.items():
        for key, text in figures.items():
            decimals = len(text.split(".")[1]) if "." in text else 0
            got = results[scenario][law][key]
            assert abs(got - float(text)) <= 0.5 * 10 ** -decimals + 1e-12, (scenario, law, key, got, text)


def test_the_ripple_weights_converge_to_the_twins_values(paper):
    """README: averaged over the last 3 s at full amplitude (6-9 s) the six ripple weights of
    DCARC1 lie within 1.3 % of the twin's (each within 0.35 mV; held here at 3 % and 0.5 mV),
    while they swing by up to 3 mV about them within each period."""
    theta = paper[1]["sine_loaded"]["DCARC1"].theta[:, 3:9]
    mean = theta[int(6.0 / T):int(9.0 / T)].mean(axis=0)
    assert np.linalg.norm(mean - TWIN_RIPPLE_V) <= 0.03 * np.linalg.norm(TWIN_RIPPLE_V)
    assert np.all(np.abs(mean - TWIN_RIPPLE_V) <= 0.5e-3)
    assert np.abs(theta[int(6.0 / T):int(9.0 / T)] - TWIN_RIPPLE_V).max() <= 4e-3
    # and they had to get there: they start at 0
    assert np.all(paper[1]["sine_loaded"]["DCARC1"].theta[0, 3:9] == 0.0)


def _run_with_box(a_r1s_max_V):
    cfg = DcarcConfig(theta_max=THETA_MAX[:3] + (a_r1s_max_V,) + THETA_MAX[4:])
    return run_closed_loop(Controller(Dcarc(cfg)), Stage(StageParams()), Sine(duration_s=3.0))


def test_the_bounds_check_holds_when_theta_is_driven_into_its_bound():
    """The paper's box never brings θ̂ within 17 % of a bound, so a bounds check on it cannot
    fail. Here A_r1s,max = 0.01 V lies below the twin's 0.025 V: θ̂ is driven onto its bound
    and held there while the ripple pushes it, and the check still holds (projection, eq. 29)."""
    run = _run_with_box(0.01)
    assert run.theta[:, 3].max() == 0.01                       # reached, exactly
    assert np.sum(run.theta[:, 3] == 0.01) > 100               # held there: 234 samples seen
    assert run.theta_within_bounds() is True


def test_the_bounds_check_fails_for_a_law_without_projection(monkeypatch):
    """The same run with eq. (29) switched off: θ̂ passes its bound and the check says so."""
    monkeypatch.setattr(dcarc_module, "project", lambda theta, lo, hi: list(theta))
    run = _run_with_box(0.01)
    assert run.theta[:, 3].max() > 0.01
    assert run.theta_within_bounds() is False
