"""Close the loop on the twin: undeclared effect in, found from telemetry, compensated, less error."""
import json

import pytest

from arcdrive.clients.cli import main
from arcdrive.clients.compose.close_loop import run_close_loop

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("spec, kind, key, value", [
    ("position_periodic:period_m=0.0237,amplitude_v=0.01", "position_periodic", "period_m", 0.0237),
    ("time_periodic:frequency_hz=37,amplitude_v=0.01", "time_periodic", "frequency_hz", 37.0),
])
def test_effect_found_added_and_tracking_improves(spec, kind, key, value):
    result = run_close_loop([spec], duration_s=10.0).to_dict()
    found = [e for e in result["effects"] if e["kind"] == kind]
    assert found, f"the analyzer did not name {kind}: {result['effects']}"
    assert found[0]["params"][key] == pytest.approx(value, rel=0.03)
    assert {a["kind"] for a in result["added"]} >= {kind}
    assert {a["term"] for a in result["added"] if a["kind"] == kind} == {"sin", "cos"}
    assert [a["parameter"] for a in result["added"] if a["kind"] == kind][0] == pytest.approx(value, rel=0.03)
    before, after = result["before"], result["after"]
    assert after["L2e_um"] <= 0.8 * before["L2e_um"]          # the margin we state: at least 20 % less
    assert after["e_M_um"] < before["e_M_um"]
    assert before["theta_within_bounds"] and after["theta_within_bounds"]


def test_cli_close_loop_json(capsys, tmp_path):
    rc = main(["experiment", "close-loop", "--effect", "time_periodic:frequency_hz=23,amplitude_v=0.02",
               "--duration-s", "6", "--json", "--keep", str(tmp_path)])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert set(out) >= {"effects", "before", "after"}
    assert out["after"]["L2e_um"] < out["before"]["L2e_um"]
    header = (tmp_path / "close_loop_before.csv").read_text().splitlines()[0]
    assert header == "t_s,y_m,u_V,y_d_m"
