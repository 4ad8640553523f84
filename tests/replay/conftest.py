"""EMPS measurements and the twin the analyzer builds from the estimation run (once per session)."""
from __future__ import annotations

import tomllib

import pytest

from _emps_replay import EMPS, FIT_COLUMNS, G_TAU, PULSES, REPLAY_COLUMNS
from arcdrive.clients.ident import analyze, load, load_model, parse_columns
from arcdrive.clients.ident.twinout import base_toml, twin_toml
from arcdrive.twin.config import load_twin_config


@pytest.fixture(scope="session")
def emps_runs():
    return {"estimation": load(EMPS / "emps_estimation.csv", parse_columns(REPLAY_COLUMNS)),
            "pulses": load(EMPS / "emps_pulses.csv", parse_columns(REPLAY_COLUMNS + PULSES))}


@pytest.fixture(scope="session")
def emps_twin():
    """(twin, base) as (params, effects) pairs, and the twin's TOML text, from the estimation run."""
    path = EMPS / "emps_estimation.csv"
    result = analyze(load(path, parse_columns(FIT_COLUMNS)), load_model("emps_zoh"))
    twin, base = twin_toml(result, str(path), G_TAU), base_toml(result, str(path), G_TAU)
    return load_twin_config(tomllib.loads(twin)), load_twin_config(tomllib.loads(base)), twin
