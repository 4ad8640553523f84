"""Config files: every arcdrive program takes TOML (the daemon, the twin, the analyzer's model),
and reads it here so that an unreadable or malformed file is one ConfigError everywhere."""
from __future__ import annotations

import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from arcdrive.protocol.errors import ConfigError


def parse_toml(text: str, what: str) -> dict[str, Any]:
    """``text`` as TOML; ``what`` names the file in the error."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{what} is not valid TOML: {err}") from err


def read_toml(source: str | Path | Mapping[str, Any], what: str) -> dict[str, Any]:
    """A config given as a file path, or already parsed (a mapping, copied)."""
    if isinstance(source, Mapping):
        return dict(source)
    path = Path(source)
    try:
        text = path.read_text()
    except OSError as err:
        raise ConfigError(f"{what} {path}: {err.strerror}; give a readable TOML file") from err
    except UnicodeDecodeError as err:
        raise ConfigError(f"{what} {path} is not UTF-8 text (byte {err.start}: "
                          f"0x{err.object[err.start]:02x}); TOML files are UTF-8") from err
    return parse_toml(text, f"{what} {path}")
