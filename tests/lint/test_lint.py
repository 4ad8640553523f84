"""ruff on the whole tree and mypy on the sans-IO core (the protocol, the control law, the
twin's plant) find nothing. Each runs from the repository root with its config beside this
file; each is shown to find a planted fault, so a silent checker cannot pass."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BIN = Path(sys.executable).parent
TREES = ("protocol", "twin", "service", "clients", "tests")
CORE = ("-p", "arcdrive.protocol", "-p", "arcdrive.service.law", "-m", "arcdrive.twin.plant")


def _run(*argv: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=600)


def _ruff(*paths: str) -> subprocess.CompletedProcess:
    return _run(str(BIN / "ruff"), "check", "--no-cache", "--config", str(HERE / "ruff.toml"), *paths)


def _mypy(*targets: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return _run(str(BIN / "mypy"), "--config-file", str(HERE / "mypy.ini"), *targets, cwd=cwd)


def test_ruff_finds_nothing():
    run = _ruff(*TREES)
    assert run.returncode == 0, run.stdout + run.stderr


def test_mypy_finds_nothing_in_the_core():
    run = _mypy(*CORE)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "no issues found" in run.stdout, run.stdout


def test_both_checkers_find_a_planted_fault(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("import os\n\n\ndef half(x: int) -> int:\n    return x / 2\n")
    ruff = _ruff(str(bad))
    assert ruff.returncode != 0 and "F401" in ruff.stdout, ruff.stdout
    mypy = _mypy("--no-incremental", "--cache-dir", str(tmp_path / "cache"), str(bad), cwd=tmp_path)
    assert mypy.returncode != 0 and "Incompatible return value" in mypy.stdout, mypy.stdout
