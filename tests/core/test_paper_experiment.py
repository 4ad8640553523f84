"""The paper's comparisons on the twin, checked against the issue's acceptance figures."""
import json

import pytest

from arcdrive.clients.cli import main
from arcdrive.clients.compose.paper import run_paper


@pytest.fixture(scope="module")
def results():
    res, _ = run_paper()
    return res["scenarios"]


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
