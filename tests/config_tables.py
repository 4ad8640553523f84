"""Config files and docstrings held to the keys declared with ``setting``: a walk over every
table and key of a TOML file that fails on a table or key nobody declares (no sub-table is
skipped), and the ``key = value`` lines of a docstring by table. Shared by
tests/service/test_config_keys.py and tests/core/test_twin_config_keys.py."""
from __future__ import annotations

import dataclasses
import re
import tomllib
from collections.abc import Callable, Iterator
from typing import Any

from arcdrive.runtime.settings import declared, reference, required, within

HEADER = re.compile(r"^\s*\[(\[?)([\w.]+)\]\]?")      # [table] or [[array of tables]]
ENTRY = re.compile(r"^\s*(\w+)\s*=\s*(.+?)\s*(?:#.*)?$")

# (a table's path, its data) -> the dataclasses declaring its keys; [] for a table that only
# holds tables (the top level, axes); None for a table nobody declares
Resolve = Callable[[str, dict], "list[type] | None"]


def walk(data: dict, resolve: Resolve, path: str = "") -> Iterator[tuple[str, str, Any, dataclasses.Field]]:
    """(table path, key, value, declaring field) for every key of ``data``, every sub-table and
    array of tables included; AssertionError at the first table or key nobody declares."""
    classes = resolve(path, data)
    assert classes is not None, f"[{path}] is not a declared table"
    keys = {name: f for cls in classes for name, f in declared(cls).items()}
    for name, value in data.items():
        inner = f"{path}.{name}" if path else name
        if isinstance(value, dict):
            yield from walk(value, resolve, inner)
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for item in value:
                yield from walk(item, resolve, inner)
        else:
            assert name in keys, f"[{path or 'top level'}] {name} is not declared"
            yield path, name, value, keys[name]


def in_range(f: dataclasses.Field, value: Any) -> bool:
    """``value`` is of the kind ``f`` declares and, as a number, within its range."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return True
    if str(f.type).startswith("int") and not isinstance(value, int):
        return False
    return within(f.metadata["key"], value)


def documented(doc: str, general: Callable[[str], str] = lambda p: p) -> list[tuple[str, dict[str, Any]]]:
    """(table path, {key: value}) per table header of ``doc``, in order, each path through
    ``general``; an array of tables gives one entry per header."""
    out: list[tuple[str, dict[str, Any]]] = []
    for line in doc.splitlines():
        if (h := HEADER.match(line)):
            out.append((general(h.group(2)), {}))
        elif out and (e := ENTRY.match(line)):
            out[-1][1][e.group(1)] = tomllib.loads(f"v = {e.group(2)}")["v"]
    return out


def plain(value: Any) -> Any:
    """A default as TOML spells it: an Enum by its value, tuples as lists."""
    value = getattr(value, "value", value)
    return [plain(v) for v in value] if isinstance(value, (tuple, list)) else value


def disagreements(where: str, cls: type, given: dict[str, Any], *, every: bool = True) -> list[str]:
    """How the documented ``given`` keys of table ``where`` disagree with ``cls``: a key not
    declared, a default not the declared one, and (``every``) a declared key left out. A key
    without a default (or with None) is documented by an example value."""
    keys = declared(cls)
    out = [f"[{where}] {k} is documented but not declared" for k in given if k not in keys]
    if every:
        out += [f"[{where}] {k} is declared but not documented" for k in keys if k not in given]
    for name, value in given.items():
        f = keys.get(name)
        if f is not None and not required(f) and f.default is not None and value != plain(f.default):
            out.append(f"[{where}] {name} = {value!r} documented; the declared default is {f.default!r}")
    return out


def reference_rows(tables: dict[str, type]) -> list[str]:
    return [line for line in reference(tables).splitlines()
            if line.startswith("| ") and not line.startswith("| key")]


def shipped_keys(path, resolve: Resolve) -> tuple[dict, int]:
    """A shipped TOML's data, each of its keys walked (declared, or the walk fails) and held
    to its declared range; with how many keys were checked."""
    data = tomllib.loads(path.read_text())
    checked = 0
    for where, name, value, f in walk(data, resolve):
        assert in_range(f, value), f"{path.name}: [{where}] {name} = {value!r} is out of its range"
        checked += 1
    return data, checked
