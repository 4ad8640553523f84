"""``arcdrive analyze --twin-out`` and ``arcdrive replay`` as a user runs them."""
from __future__ import annotations

import json

import pytest

from arcdrive.clients.cli import main

from _emps_replay import EMPS, FIT_COLUMNS, REPLAY_COLUMNS


@pytest.fixture(scope="module")
def twin_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "emps.toml"
    assert main(["analyze", str(EMPS / "emps_estimation.csv"), "--columns", FIT_COLUMNS, "--model", "emps_zoh",
                 "--json", "--twin-out", str(out)]) == 0
    return out


def test_twin_out_writes_the_twin_and_its_base(twin_file):
    text = twin_file.read_text()
    assert 'kind = "friction_asymmetry"' in text and "stribeck_velocity_m_s" in text
    assert twin_file.with_name("emps.base.toml").exists()


def test_replay_json_and_report(twin_file, tmp_path, capsys):
    capsys.readouterr()
    assert main(["replay", str(twin_file), str(EMPS / "emps_estimation.csv"), "--columns", REPLAY_COLUMNS,
                 "--controller", "emps", "--json", "--report", str(tmp_path / "r")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["baseline"].endswith("emps.base.toml")
    assert doc["input_relative_error"] < doc["rigid"]["input_relative_error"]
    assert 0 < doc["position_relative_error"] < 1e-4
    assert {p.name for p in (tmp_path / "r").iterdir()} == {"replay.json", "replay_overlay.png", "replay_zoom.png"}


@pytest.mark.parametrize("argv, said", [
    (["--controller", "plc"], "accepted: emps, daemon:CONFIG.toml"),
    (["--controller", "daemon"], "daemon:CONFIG.toml"),
    (["--controller", "emps", "--columns", "time=time_s,position=position_m,input=control_V"], "needs the reference"),
])
def test_replay_says_what_is_wrong(twin_file, capsys, argv, said):
    base = ["replay", str(twin_file), str(EMPS / "emps_estimation.csv"), "--columns", REPLAY_COLUMNS]
    code = main(base + argv)
    err = capsys.readouterr().err
    assert code != 0 and said in err and "Traceback" not in err
