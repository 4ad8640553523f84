"""Shared, session-scoped data for the analyzer tests: the synthetic stages (one vectorized
simulation for every case) and their analyses, and the EMPS measurements."""
from __future__ import annotations

from pathlib import Path

import pytest

from _sim import simulate
from ident_cases import CASES  # a conftest is not importable by name, so the cases live apart
from arcdrive.clients.ident import analyze, from_arrays

# the tests' own copy of the EMPS measurements (source, citation and terms in its README)
EMPS = Path(__file__).resolve().parents[1] / "data" / "emps"
DURATION_S = 20.0



@pytest.fixture(scope="session")
def simulated():
    """Every case's recording, from one vectorized run of the stage simulator."""
    names = list(CASES)
    data = simulate([CASES[n][0] for n in names], DURATION_S, seed=3)
    return {
        n: from_arrays(data["time_s"], data["position_m"][:, k], data["input_v"][:, k], data["reference_m"][:, k], n)
        for k, n in enumerate(names)
    }


@pytest.fixture(scope="session")
def analysed(simulated):
    """Each case analysed with the default model (paper eq. (7)), computed on first use."""
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = analyze(simulated[name])
        return cache[name]

    return get


@pytest.fixture(scope="session")
def emps_estimation():
    from arcdrive.clients.ident import load, parse_columns

    return load(EMPS / "emps_estimation.csv", parse_columns("time=time_s,position=position_m,input=force_N"))


@pytest.fixture(scope="session")
def emps_pulses():
    from arcdrive.clients.ident import load, parse_columns

    return load(EMPS / "emps_pulses.csv", parse_columns("time=time_s,position=position_m,input=force_N"))


@pytest.fixture(scope="session")
def emps_result(emps_estimation):
    from arcdrive.clients.ident import load_model

    return analyze(emps_estimation, load_model("emps"))
