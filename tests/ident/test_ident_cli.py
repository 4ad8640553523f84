"""``arcdrive analyze`` through the real dispatcher: JSON shape, readable text, --report, errors."""
from __future__ import annotations

import json

import numpy as np
import pytest

from arcdrive.clients.cli import main

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def csv_file(tmp_path_factory, simulated):
    rec = simulated["ripple-13.3mm"]
    path = tmp_path_factory.mktemp("cli") / "run.csv"
    data = np.column_stack([rec.time_s * 1e3, rec.position_m * 1e6, rec.input, rec.reference_m])
    np.savetxt(path, data, delimiter=",", header="t_ms,pos_um,u_V,ref_m", comments="", fmt="%.10g")
    return path


COLUMNS = "time=t_ms*0.001,position=pos_um*1e-6,input=u_V,reference=ref_m"


def test_json_has_the_documented_shape(csv_file, capsys):
    assert main(["analyze", str(csv_file), "--columns", COLUMNS, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) >= {"base", "effects", "final", "holdout"}
    assert set(doc["base"]) >= {"parameters", "residual_rms", "relative_error"}
    assert set(doc["holdout"]) >= {"base_residual_rms", "final_residual_rms"}
    (eff,) = doc["effects"]
    assert eff["kind"] == "position_periodic" and set(eff) >= {"params", "explained_fraction", "p_value"}
    assert eff["params"]["period_m"] == pytest.approx(0.0133, rel=0.03)
    assert doc["final"]["relative_error"] < doc["base"]["relative_error"]
    assert doc["base"]["parameters"]["mass"] == pytest.approx(0.06, rel=0.03)


def test_text_report_and_plots(csv_file, tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["analyze", str(csv_file), "--columns", COLUMNS, "--report", str(out)]) == 0
    text = capsys.readouterr().out
    assert "position_periodic: period_m = 0.0133" in text and "held-out part: relative error" in text
    for name in ("residual_time.png", "residual_position.png", "spectra.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "Effects found" in (out / "summary.md").read_text()


def test_errors_exit_2_with_a_message(csv_file, tmp_path, capsys):
    assert main(["analyze", str(csv_file), "--columns", "time=t_ms,position=nope,input=u_V"]) == 2
    assert "nope" in capsys.readouterr().err
    bad = tmp_path / "m.toml"
    bad.write_text("[filter]\ncutoff = 50\n")
    assert main(["analyze", str(csv_file), "--columns", COLUMNS, "--model", str(bad)]) == 2
    assert "filter.cutoff" in capsys.readouterr().err
