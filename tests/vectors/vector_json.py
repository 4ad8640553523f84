"""Messages ⇄ language-neutral JSON fields, shared by gen_vectors.py and the vector tests.

Enums and flags are stored as their integer ids, nested records as objects, tuples as lists,
floats as JSON numbers (Python writes the shortest repr, which reads back bit-exact).
"""
import dataclasses
import types
import typing
from enum import IntEnum, IntFlag

from arcdrive.protocol import messages


def to_fields(obj):
    if dataclasses.is_dataclass(obj):
        return {f.name: to_fields(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple):
        return [to_fields(x) for x in obj]
    if isinstance(obj, (IntEnum, IntFlag)):
        return int(obj)
    return obj


def _build(hint, value):
    origin = typing.get_origin(hint)
    if origin in (types.UnionType, typing.Union):
        if value is None:
            return None
        (inner,) = [a for a in typing.get_args(hint) if a is not type(None)]
        return _build(inner, value)
    if origin is tuple:
        return tuple(_build(typing.get_args(hint)[0], v) for v in value)
    if isinstance(hint, type) and issubclass(hint, (IntEnum, IntFlag)):
        return hint(value)
    if dataclasses.is_dataclass(hint):
        return from_fields(hint.__name__, value)
    return value


def from_fields(type_name: str, fields: dict):
    cls = getattr(messages, type_name)
    hints = typing.get_type_hints(cls)
    return cls(**{k: _build(hints[k], v) for k, v in fields.items()})
