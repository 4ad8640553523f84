"""The analyzer's modules import one another without a cycle; ``result`` is a leaf the
families, the tracer and the law extensions read."""
from __future__ import annotations

import ast
from pathlib import Path

import arcdrive.clients.ident as ident

HERE = Path(ident.__file__).parent


def _imports(name: str) -> set[str]:
    """The package's modules ``name`` imports at run time (not under TYPE_CHECKING)."""
    tree = ast.parse((HERE / f"{name}.py").read_text(encoding="utf-8"))
    out: set[str] = set()
    for node in tree.body:                      # module level only: lazy imports are not edges
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            out |= {node.module} if node.module else {a.name for a in node.names}
    return out


def test_no_module_of_the_package_imports_itself_back():
    graph = {p.stem: _imports(p.stem) for p in HERE.glob("*.py") if p.stem != "__init__"}
    seen: dict[str, int] = {}

    def visit(m: str, path: tuple[str, ...]) -> None:
        assert m not in path, " -> ".join(path + (m,))
        if seen.get(m):
            return
        for n in graph.get(m, ()):
            visit(n, path + (m,))
        seen[m] = 1

    for m in graph:
        visit(m, ())
    assert "analysis" not in _imports("basis") and "basis" not in _imports("result")
    assert _imports("result") <= {"floor", "model", "preprocess", "regress", "spectrum", "where"}
