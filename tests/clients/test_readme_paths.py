"""Every file a document or a docstring points a reader to exists: a path that moved must not
be left behind in a stale paragraph or comment.

Scanned: every tracked ``.md``, ``.py`` and ``.toml`` file. A path is a run of folders and a
file with one of the extensions below; it resolves when it names a tracked file or folder
from the repository root, from the naming file's own folder, as a package path written short
(``service/law/dcarc.py`` for ``service/src/arcdrive/service/law/dcarc.py``), or as the tail
of a tracked path (``law/dcarc.py``, ``compose/demo.py``). A bare upper-case document name
(``FAULTS.md``), and in a document a bare file name in backticks, must be the name of a
tracked file. Not checked: what a run writes (``out/``),
what lies beside the repository (``../``), placeholders in capitals (``DIR/``, ``PATH/TO/``)
and addresses (``https://``).
"""
from __future__ import annotations

import re
import subprocess
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("protocol", "twin", "service", "clients")
EXTENSIONS = "py|md|toml|json5|json|sh|dbc|eds|csv|service|rules"
PATH = re.compile(rf"(?<![\w./:-])((?:[\w.-]+/)+[\w.-]+\.(?:{EXTENSIONS}))(?![\w/])")
DOC_NAME = re.compile(r"(?<![\w./-])([A-Z][A-Z_-]+\.md)\b")
BARE = re.compile(r"`([\w-]+\.(?:py|toml|json5|sh))`")   # `trace.py` in a folder's README
PLACEHOLDER = re.compile(r"(?:^|/)[A-Z][A-Z_]*/")


@cache
def tracked() -> tuple[frozenset[str], frozenset[str]]:
    """(tracked files, tracked files and the folders that hold them), relative to ROOT."""
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    files = frozenset(out.stdout.split())
    folders = {parent.as_posix() for f in files for parent in Path(f).parents}
    return files, files | folders


def resolves(path: str, source: str) -> bool:
    _, known = tracked()
    if path in known:
        return True
    beside = (ROOT / source).parent / path
    if beside.resolve().is_relative_to(ROOT) and beside.resolve().relative_to(ROOT).as_posix() in known:
        return True
    head, _, rest = path.partition("/")
    if head in PACKAGES and f"{head}/src/arcdrive/{head}/{rest}" in known:
        return True
    if head == "arcdrive" and any(f"{p}/src/{path}" in known for p in PACKAGES):
        return True
    return any(k.endswith("/" + path) for k in known)


def exempt(path: str) -> bool:
    return path.startswith(("out/", "../")) or bool(PLACEHOLDER.search(path))


def unresolved(source: str) -> list[str]:
    text = (ROOT / source).read_text(encoding="utf-8")
    files, _ = tracked()
    names = {Path(f).name for f in files}
    bad = [p for p in PATH.findall(text) if not exempt(p) and not resolves(p, source)]
    bad += [n for n in DOC_NAME.findall(text) if n not in names]
    if source.endswith(".md"):
        bad += [n for n in BARE.findall(text) if n not in names]
    return sorted(set(bad))


def _sources() -> list:
    files, _ = tracked()
    this = Path(__file__).resolve().relative_to(ROOT).as_posix()   # its examples are made up
    return sorted(f for f in files if f.endswith((".md", ".py", ".toml")) and f != this)


@pytest.mark.parametrize("source", _sources())
def test_every_path_a_file_names_exists(source):
    missing = unresolved(source)
    assert not missing, f"{source} names files that do not exist: {missing}"


def test_the_scan_finds_paths_and_flags_a_missing_one():
    # the pattern finds the README's paths at all, and a name that resolves nowhere is caught
    assert len(set(PATH.findall((ROOT / "README.md").read_text()))) > 20
    assert resolves("service/law/dcarc.py", "README.md") and resolves("law/PAPER.md", "twin/x.py")
    assert not resolves("service/law/nowhere.py", "README.md")
    assert exempt("out/mutation/report.md") and exempt("PATH/TO/protocol/README.md")
    assert DOC_NAME.findall("see NOTES.md item 2, and law/PAPER.md") == ["NOTES.md"]
