"""Each config key is declared once (schema.py, with ``setting``): the loader reads every number
through that declaration, and the package docstring and the shipped TOMLs in deploy/ agree
with it. Checked both ways: a key documented or shipped that the schema does not declare
fails, and so does a declared key the docstring leaves out or gives another default."""
from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

import arcdrive.service.config as config_package
from arcdrive.protocol.errors import ConfigError
from arcdrive.service.config import load_config
from arcdrive.service.config.schema import TABLES
from arcdrive.service.config.settings import declared, reference

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "deploy").glob("axis-*.toml"))
HEADER = re.compile(r"^\s*\[([\w.]+)\]")
ENTRY = re.compile(r"^\s*(\w+)\s*=\s*(.+?)\s*(?:#.*)?$")


def _table(path: str) -> str:
    """A TOML table path with its axis name generalised: axes.x.safety -> axes.<name>.safety."""
    return re.sub(r"^axes\.\w+", "axes.<name>", path)


def documented() -> dict[str, dict[str, object]]:
    """{table: {key: value}} of the ``key = value`` lines in the package docstring."""
    out: dict[str, dict[str, object]] = {}
    where = None
    for line in config_package.__doc__.splitlines():
        if (h := HEADER.match(line)):
            where = _table(h.group(1))
            out.setdefault(where, {})
        elif where is not None and (e := ENTRY.match(line)):
            out[where][e.group(1)] = tomllib.loads(f"v = {e.group(2)}")["v"]
    return out


def _plain(value: object) -> object:
    return getattr(value, "value", value)          # an Enum as TOML spells it


def test_the_docstring_documents_every_declared_key_with_its_default():
    docs = documented()
    for where, cls in TABLES.items():
        keys = declared(cls)
        assert set(docs[where]) - set(keys) == set(), f"[{where}] documents undeclared keys"
        assert set(keys) - set(docs[where]) == set(), f"[{where}] leaves declared keys out"
        for name, f in keys.items():
            if f.default is not None:              # None: an example value for an optional key
                assert docs[where][name] == _plain(f.default), f"[{where}] {name}"


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_key_is_declared_and_in_its_range(path):
    data = tomllib.loads(path.read_text())
    checked = 0
    for where, cls in TABLES.items():
        parts = where.split(".")
        tables = [data.get(parts[0], {})] if parts[0] != "axes" else list(data.get("axes", {}).values())
        for t in tables:
            for part in parts[2:]:
                t = t.get(part, {})
            keys = declared(cls)
            for name, value in t.items():
                if isinstance(value, dict):
                    continue                       # a sub-table: checked as its own table
                assert name in keys, f"{path.name}: [{where}] {name} is not declared"
                k = keys[name].metadata["key"]
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    assert k.lo is None or value > k.lo or (value == k.lo and not k.lo_open), name
                    assert k.hi is None or value <= k.hi, name
                checked += 1
    assert checked > 15


NUMBERS = [(where, name) for where, cls in TABLES.items() for name, f in declared(cls).items()
           if f.metadata["key"].lo is not None]


def _data(where: str, name: str, value: object) -> dict:
    path = where.replace("<name>", "x").split(".")
    data: dict = {"axes": {"x": {}}}
    t = data
    for part in path:
        t = t.setdefault(part, {})
    t[name] = value
    return data


@pytest.mark.parametrize("where,name", NUMBERS)
def test_the_loader_takes_each_range_from_the_declaration(where, name):
    cls = TABLES[where]
    k = declared(cls)[name].metadata["key"]
    integer = str(declared(cls)[name].type).startswith("int")
    step = 1 if integer else abs(k.lo) * 1e-3 + 1e-9
    below = int(k.lo) - 1 if integer else k.lo - step
    with pytest.raises(ConfigError, match=re.escape(name)):
        load_config(_data(where, name, below))
    if not k.lo_open and name != "stroke_max_m":   # at its lowest it cannot lie above stroke_min_m
        load_config(_data(where, name, int(k.lo) if integer else k.lo))


def test_the_reference_has_a_row_per_declared_key():
    text = reference(TABLES)
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| key")]
    assert len(rows) == sum(len(declared(c)) for c in TABLES.values())
    assert "| watchdog_s | s | 0.05 | [0.001, 10] | no fresh feedback for this long" in text
    assert "| queue_size | – | 1024 | [8, 1,000,000] |" in text
