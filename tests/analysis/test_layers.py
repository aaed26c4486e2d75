"""The package layers: the core (``zmpbench``) imports nothing from ``analysis``."""

from __future__ import annotations

import ast
from pathlib import Path

import zmpbench

#: The command line is being moved to ``analysis/cli.py``; until then it is the one exception.
EXEMPT = {"cli.py"}


def _imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_the_core_imports_nothing_from_analysis():
    root = Path(zmpbench.__file__).parent
    upward = {}
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel in EXEMPT:
            continue
        found = sorted(m for m in _imported_modules(path) if m.split(".")[0] == "analysis")
        if found:
            upward[rel] = found
    assert upward == {}
