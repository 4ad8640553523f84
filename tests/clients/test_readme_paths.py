"""Every file the README points a reader to exists: a path that moved (the analyzer went from
service/ to clients/) must not be left behind in a stale paragraph."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# `protocol/README.md`, `service/src/…/x.py`, `tests/compose/test_demo.py`: a folder, then a file
PATH = re.compile(r"`((?:protocol|twin|service|clients|deploy|tests)/[\w./-]+\.(?:py|md|toml|json5|sh))`")


def test_every_path_the_readme_names_exists():
    named = set(PATH.findall((ROOT / "README.md").read_text()))
    assert len(named) > 20  # the pattern finds the README's paths at all
    missing = sorted(p for p in named if not (ROOT / p).exists())
    assert not missing, f"README names files that do not exist: {missing}"
