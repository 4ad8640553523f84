"""The layers the README states hold in the code: import-linter checks the contracts of
importlinter.ini beside this file, and the two rules it cannot state are checked here with
its graph library (grimp): only compose imports both the twin and the service, and the pure
protocol imports with no zenoh installed (and, in tests/protocol/test_protocol_pure.py, with
nothing but the standard library)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import grimp

HERE = Path(__file__).resolve().parent
CONFIG = HERE / "importlinter.ini"
LINT = Path(sys.executable).with_name("lint-imports")
PACKAGES = ("arcdrive.protocol", "arcdrive.runtime", "arcdrive.twin", "arcdrive.service",
            "arcdrive.clients")
COMPOSE = "arcdrive.clients.compose"


def _lint(config: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(LINT), "--config", str(config), "--no-cache", "--no-logo"],
                          capture_output=True, text=True, timeout=120)


def test_every_import_linter_contract_is_kept():
    run = _lint(CONFIG)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "5 kept, 0 broken" in run.stdout, run.stdout


def test_a_contract_that_the_code_breaks_is_reported_broken(tmp_path):
    # the service does import the protocol: a contract forbidding it must fail
    config = tmp_path / "broken.ini"
    config.write_text("[importlinter]\nroot_packages =\n    arcdrive.protocol\n    arcdrive.service\n\n"
                      "[importlinter:contract:x]\nname = probe\ntype = forbidden\n"
                      "source_modules =\n    arcdrive.service\nforbidden_modules =\n    arcdrive.protocol\n")
    run = _lint(config)
    assert run.returncode != 0 and "BROKEN" in run.stdout, run.stdout


def test_only_compose_imports_both_the_twin_and_the_service():
    graph = grimp.build_graph(*PACKAGES)
    meet = []
    for module in sorted(graph.modules):
        if module == COMPOSE or module.startswith(COMPOSE + "."):
            continue
        imported = graph.find_modules_directly_imported_by(module)
        if any(i.startswith("arcdrive.twin") for i in imported) and \
                any(i.startswith("arcdrive.service") for i in imported):
            meet.append(module)
    assert not meet, f"the twin and the service meet outside compose in: {meet}"


def test_the_pure_protocol_imports_with_no_zenoh():
    graph = grimp.build_graph("arcdrive.protocol")
    pure = sorted(graph.modules)
    assert "arcdrive.protocol.codec" in pure and len(pure) > 20
    code = ("import sys; sys.modules['zenoh'] = None\n"      # any import of zenoh now fails
            "import importlib\n"
            f"for m in {pure!r}: importlib.import_module(m)\n"
            "assert 'zenoh' not in [k for k, v in sys.modules.items() if v is not None]\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
