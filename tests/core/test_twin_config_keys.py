"""Each key of the twin's config file (``arcdrive twin --config``: [node], [node.zenoh],
[node.can], [stage], [friction], [ripple], [options], [[effects]]) is declared once with
``setting``: the loaders read every number through that declaration, and the docstrings of
``arcdrive.twin.config`` and ``arcdrive.twin.node.app`` and the shipped deploy/twin-*.toml
agree with it, both ways."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from config_tables import disagreements, documented, reference_rows, shipped_keys, walk

import arcdrive.twin.config as twin_config
import arcdrive.twin.node.app as node_app
from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime.settings import declared, key_of, required
from arcdrive.twin.config import EFFECT_KINDS, EffectEntry
from arcdrive.twin.node.app import load_node_config
from arcdrive.twin.node.settings import TABLES

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "deploy").glob("twin-*.toml"))
PLAIN = [w for w in TABLES if not w.startswith("effects")]      # tables that are not [[effects]]


def resolve(path: str, data: dict) -> list[type] | None:
    """The dataclasses declaring the keys of the twin's table at ``path``."""
    if path == "":
        return []
    if path == "effects":              # an [[effects]] entry: its kind's keys
        cls = EFFECT_KINDS.get(data.get("kind"))
        return None if cls is None else [EffectEntry, cls]
    return [TABLES[path]] if path in TABLES else None


def _docs() -> list[tuple[str, dict]]:
    return documented(node_app.__doc__ or "") + documented(twin_config.__doc__ or "")


def test_every_kind_of_effect_is_declared():
    assert {cls for name, cls in TABLES.items() if name.startswith("effects: ")} == set(EFFECT_KINDS.values())
    assert {k for name in TABLES if name.startswith("effects: ") for k in name[9:].split(", ")} == set(EFFECT_KINDS)


def test_the_docstrings_document_every_declared_key_with_its_default():
    docs = _docs()
    tables = dict(d for d in docs if d[0] != "effects")
    assert set(tables) == set(PLAIN) - {"effects"}
    wrong = [w for where in tables for w in disagreements(where, TABLES[where], tables[where])]
    entries = [given for where, given in docs if where == "effects"]
    assert entries, "the docstring shows no [[effects]] entry"
    for given in entries:                  # each effect shown with every key of its kind
        cls = EFFECT_KINDS[given["kind"]]
        wrong += disagreements(f"effects: {given['kind']}", cls,
                               {k: v for k, v in given.items() if k not in declared(EffectEntry)})
    assert wrong == []


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_key_is_declared_and_in_its_range(path):
    data, checked = shipped_keys(path, resolve)
    assert checked >= 8
    load_node_config(_without_files(data))          # and the loader takes it


def _without_files(data: dict) -> dict:
    """``data`` without the zenoh config_file, which names a file of the target host."""
    zenoh = {k: v for k, v in data.get("node", {}).get("zenoh", {}).items() if k != "config_file"}
    zenoh.setdefault("allow_insecure", True)       # a routed twin's endpoints need the file's TLS
    return data | {"node": data.get("node", {}) | {"zenoh": zenoh}}


def test_the_walk_fails_an_undeclared_table_or_key():
    with pytest.raises(AssertionError, match=r"\[node.zenohh\] is not a declared table"):
        list(walk({"node": {"zenohh": {}}}, resolve))
    with pytest.raises(AssertionError, match=r"\[effects\] is not a declared table"):
        list(walk({"effects": [{"kind": "no_such_effect"}]}, resolve))
    with pytest.raises(AssertionError, match=r"\[effects\] centre_m is not declared"):
        list(walk({"effects": [{"kind": "input_delay", "delay_s": 0.0, "centre_m": 0.0}]}, resolve))


def _data(where: str, name: str, value: object) -> dict:
    if where.startswith("effects: "):
        kind = where[9:].split(", ")[0]
        entry = {k: 0.5 for k, f in declared(TABLES[where]).items() if required(f)}
        return {"effects": [entry | {"kind": kind, name: value}]}
    data: dict = {}
    t = data
    for part in where.split("."):
        t = t.setdefault(part, {})
    t[name] = value
    return data


def _bounded(side: str) -> list[tuple[str, str]]:
    return [(where, name) for where, cls in TABLES.items() for name, f in declared(cls).items()
            if getattr(f.metadata["key"], side) is not None]


def _integer(where: str, name: str) -> bool:
    return str(declared(TABLES[where])[name].type).startswith("int")


@pytest.mark.parametrize("where,name", _bounded("lo"))
def test_the_loader_takes_each_lower_bound_from_the_declaration(where, name):
    k = key_of(TABLES[where], name)
    below = int(k.lo) - 1 if _integer(where, name) else k.lo - abs(k.lo) * 1e-3 - 1e-9
    with pytest.raises(ConfigError, match=re.escape(f"{name} = {below!r}") + r".*accepted"):
        load_node_config(_data(where, name, below))
    if not k.lo_open:
        load_node_config(_data(where, name, int(k.lo) if _integer(where, name) else k.lo))


@pytest.mark.parametrize("where,name", _bounded("hi"))
def test_the_loader_takes_each_upper_bound_from_the_declaration(where, name):
    k = key_of(TABLES[where], name)
    above = int(k.hi) + 1 if _integer(where, name) else k.hi + abs(k.hi) * 1e-3 + 1e-9
    with pytest.raises(ConfigError, match=re.escape(f"{name} = {above!r}") + r".*accepted"):
        load_node_config(_data(where, name, above))
    load_node_config(_data(where, name, int(k.hi) if _integer(where, name) else k.hi))


def test_a_bad_value_names_the_key_and_its_range():
    with pytest.raises(ConfigError, match=r"options.computation_delay_samples = 2; an integer in \[0, 1\]"):
        load_node_config({"options": {"computation_delay_samples": 2}})
    with pytest.raises(ConfigError, match=r"effects\[0\] \(input_delay\).delay_s = 2.0; a number in "
                                          r"\[0.0, 1.0\] s"):
        load_node_config({"effects": [{"kind": "input_delay", "delay_s": 2.0}]})


def test_the_reference_has_a_row_per_declared_key():
    from arcdrive.runtime.settings import reference
    rows = reference_rows(TABLES)
    assert len(rows) == sum(len(declared(c)) for c in TABLES.values())
    assert "| delay_s | s | required | [0, 1] | the drive force acts this long after the command |" in rows
    assert "`[node.can]`" in reference(TABLES)
