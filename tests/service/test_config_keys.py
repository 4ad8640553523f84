"""Each config key of the daemon is declared once (``setting``: schema.py, the drive's FaultPlan,
the laws' config dataclasses for their gains): the loader reads every number through that
declaration, and the package docstring and the shipped TOMLs in deploy/ agree with it. Checked
both ways: a key or table documented or shipped that nothing declares fails, and so does a
declared key the docstring leaves out or gives another default."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from config_tables import disagreements, documented, plain, reference_rows, shipped_keys, walk

import arcdrive.service.config as config_package
from arcdrive.protocol.errors import ConfigError
from arcdrive.service.config import load_config
from arcdrive.service.config.schema import GAINS, TABLES, LawTable
from arcdrive.service.config.settings import declared, default_of, key_of
from arcdrive.service.drive import BACKENDS
from arcdrive.service.config.load import _backend_keys
from arcdrive.service.law import LAWS, gain_keys, law_of

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "deploy").glob("axis-*.toml"))
LAW = "axes.<name>.law"
DOC = config_package.__doc__ or ""


def _general(path: str) -> str:
    """A TOML table path with its axis name generalised: axes.x.safety -> axes.<name>.safety."""
    return re.sub(r"^axes\.\w+", "axes.<name>", path)


def resolve(path: str, data: dict) -> list[type] | None:
    """The dataclasses declaring the keys of the daemon's table at ``path``."""
    where = _general(path)
    if where in ("", "axes"):
        return []
    if where == LAW:                   # LawTable's keys and the gains of the law it names
        return [LawTable, LAWS[law_of(data.get("name", default_of(LawTable, "name")))].config]
    return [TABLES[where]] if where in TABLES else None


def test_every_table_of_an_axis_is_declared():
    """What the loader reads is what TABLES declares: its sub-tables, the backends' own keys,
    the laws' gains."""
    assert {w for w in TABLES if not w.startswith(LAW + ":")} >= {
        "loop", "zenoh", "stream", "axes.<name>", LAW, "axes.<name>.drive",
        "axes.<name>.drive.faults", "axes.<name>.safety", "axes.<name>.motion"}
    backend_keys = {k for name in BACKENDS for k in _backend_keys(name)}
    assert {"backend", *backend_keys} == set(declared(TABLES["axes.<name>.drive"]))
    for law, entry in LAWS.items():
        assert set(gain_keys(law)) == set(declared(entry.config)) | set(entry.nested)
        assert any(cls is entry.config and law.name in w for w, cls in GAINS.items())
        for name, cls in entry.nested.items():
            assert TABLES[f"{LAW}.{name}"] is cls and set(declared(cls)) == {
                f for f in cls.__dataclass_fields__}


def test_the_docstring_documents_every_declared_key_with_its_default():
    docs = dict(documented(DOC, _general))
    wrong = []
    for where, cls in TABLES.items():
        if where.startswith(LAW + ":"):
            continue                       # the gains: the test below
        given = docs.get(where)
        assert given is not None, f"[{where}] is not documented"
        if where == LAW:
            given = {k: v for k, v in given.items() if k in declared(LawTable)}
        wrong += disagreements(where, cls, given)
    assert not set(docs) - set(TABLES), "documented tables nothing declares"
    assert wrong == []


def test_the_docstring_documents_the_gains_with_their_defaults():
    """The gains shown have the defaults of the law shown; every gain of every law is named."""
    given = dict(documented(DOC, _general))[LAW]
    law = law_of(given["name"])
    entry = LAWS[law]
    gains = {k: v for k, v in given.items() if k not in declared(LawTable)}
    assert gains, "the docstring shows no gain"
    defaults = {k: entry.preset.get(k, f.default) for k, f in declared(entry.config).items()}
    wrong = [f"{k} is not a gain of {law.name}" for k in gains if k not in defaults]
    wrong += [f"{k} = {v!r}, declared {defaults[k]!r}" for k, v in gains.items()
              if k in defaults and v != plain(defaults[k])]
    assert wrong == []
    for where, cls in GAINS.items():
        for name in declared(cls):
            assert re.search(rf"\b{name}\b", DOC), f"[{where}] {name} is not named in the docstring"


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_key_is_declared_and_in_its_range(path):
    data, checked = shipped_keys(path, resolve)
    assert checked > 15


def test_the_walk_fails_an_undeclared_table_or_key():
    """No sub-table is skipped: one nobody declares fails the walk, as an unknown key does."""
    with pytest.raises(AssertionError, match=r"\[axes.x.drive.fault\] is not a declared table"):
        list(walk({"axes": {"x": {"drive": {"fault": {"loss_p": 0.1}}}}}, resolve))
    with pytest.raises(AssertionError, match=r"\[axes.x.law\] k_p_v_per_m is not declared"):
        list(walk({"axes": {"x": {"law": {"name": "DCARC1", "k_p_v_per_m": 1.0}}}}, resolve))
    with pytest.raises(AssertionError, match=r"\[top level\] period_s is not declared"):
        list(walk({"period_s": 1e-3}, resolve))


def _bounded(side: str) -> list[tuple[str, str]]:
    return [(where, name) for where, cls in TABLES.items() for name, f in declared(cls).items()
            if getattr(f.metadata["key"], side) is not None]


def _data(where: str, name: str, value: object) -> dict:
    path, _, laws = where.partition(": ")
    data: dict = {"axes": {"x": {}}}
    t = data
    for part in path.replace("<name>", "x").split("."):
        t = t.setdefault(part, {})
        if part == "drive":
            t["backend"] = "can"           # the drive's number keys are the can backend's
    if laws:
        t["name"] = laws.split(", ")[0]
    t[name] = value
    return data


def _step(where: str, name: str) -> tuple[bool, float]:
    f = declared(TABLES[where])[name]
    bound = f.metadata["key"].lo if f.metadata["key"].lo is not None else f.metadata["key"].hi
    integer = str(f.type).startswith("int")
    return integer, 1 if integer else abs(bound) * 1e-3 + 1e-9


@pytest.mark.parametrize("where,name", _bounded("lo"))
def test_the_loader_takes_each_lower_bound_from_the_declaration(where, name):
    k = key_of(TABLES[where], name)
    integer, step = _step(where, name)
    with pytest.raises(ConfigError, match=re.escape(name)):
        load_config(_data(where, name, int(k.lo) - 1 if integer else k.lo - step))
    if not k.lo_open and name != "stroke_max_m":   # at its lowest it cannot lie above stroke_min_m
        load_config(_data(where, name, int(k.lo) if integer else k.lo))


@pytest.mark.parametrize("where,name", _bounded("hi"))
def test_the_loader_takes_each_upper_bound_from_the_declaration(where, name):
    k = key_of(TABLES[where], name)
    integer = str(declared(TABLES[where])[name].type).startswith("int")
    above = int(k.hi) + 1 if integer else k.hi + abs(k.hi) * 1e-3 + 1e-9
    with pytest.raises(ConfigError, match=re.escape(f"{name} = {above!r}")):
        load_config(_data(where, name, above))
    if name != "stroke_min_m":                     # at its highest it cannot lie below stroke_max_m
        load_config(_data(where, name, int(k.hi) if integer else k.hi))


def test_a_bad_gain_names_the_key_and_its_range():
    with pytest.raises(ConfigError, match=r"axes.x.law.k1_per_s = -1.0; a number in \(0.0, inf\] 1/s"):
        load_config({"axes": {"x": {"law": {"name": "DCARC1", "k1_per_s": -1.0}}}})
    with pytest.raises(ConfigError, match=r"axes.x.drive.faults.loss_p = 2.0; a number in \[0.0, 1.0\]"):
        load_config({"axes": {"x": {"drive": {"faults": {"loss_p": 2.0}}}}})
    with pytest.raises(ConfigError, match=r"axes.x.drive.faults.loss_q = .* accepted in "
                                          r"axes.x.drive.faults: loss_p, delay_cycles"):
        load_config({"axes": {"x": {"drive": {"faults": {"loss_q": 2.0}}}}})


def test_the_reference_has_a_row_per_declared_key():
    rows = reference_rows(TABLES)
    assert len(rows) == sum(len(declared(c)) for c in TABLES.values())
    assert all(row.replace("\\|", "").count("|") == 6 for row in rows), "a row of other than 5 cells"
    text = "\n".join(rows)
    assert "| watchdog_s | s | 0.05 | [0.001, 10] | no fresh feedback for this long" in text
    assert "| queue_size | – | 1024 | [8, 1,000,000] |" in text
    assert "| k1_per_s | 1/s | 400 | (0, inf] | k1 of eq. (12) |" in text
    assert "| node_id | – | 1 | [1, 127] | can: the CiA 402 node id |" in text
