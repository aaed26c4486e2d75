"""Imports flow one way: zmpbench (core) <- generators <- analysis <- paper_repro.

Every ``.py`` of the four packages is parsed with :mod:`ast`; every import counts, also one inside
a function (a lazy import is still a dependency), and so does ``importlib.import_module`` /
``__import__`` of a constant name. A file fails, naming the file and the line, when it

* imports a package above its own (``zmpbench`` importing ``analysis``, ...);
* imports another package's private name: ``from X import _name``, ``import X._mod``,
  ``from X._mod import name``, or reads ``mod._name`` of a module it imported from another
  package (the standard library's own modules excepted: ``sys._getframe`` is its API).

:data:`EXCEPTIONS` lists the violations that are known and owned by work in progress; an entry
that no longer matches fails too, so the list only shrinks.
"""

from __future__ import annotations

import ast
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: The layers, lowest first: a package may import its own and the ones before it.
LAYERS = ("zmpbench", "generators", "analysis", "paper_repro")
RANK = {name: i for i, name in enumerate(LAYERS)}
#: (file, imported module) -> why it is allowed for now.
EXCEPTIONS: dict[tuple[str, str], str] = {}


@dataclass(frozen=True)
class Violation:
    file: str
    line: int
    module: str
    what: str

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.what}"


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _package(module: str) -> str:
    return module.split(".")[0]


def _is_stdlib(module: str) -> bool:
    return _package(module) in sys.stdlib_module_names


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    """The absolute module of ``from <node> import ...`` in ``module``."""
    if not node.level:
        return node.module or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _dynamic_target(node: ast.Call) -> str | None:
    """The constant module name (or its constant prefix) of ``importlib.import_module(...)`` or
    ``__import__(...)``."""
    f = node.func
    name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else None
    if name not in ("import_module", "__import__") or not node.args:
        return None
    arg = node.args[0]
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        return arg.value
    if isinstance(arg, ast.JoinedStr) and arg.values:
        first = arg.values[0]
        if isinstance(first, ast.Constant) and isinstance(first.value, str):
            return first.value.rstrip(".") or None
    return None


def _attribute_chain(node: ast.Attribute) -> tuple[str, list[str]] | None:
    attrs: list[str] = []
    cur: ast.expr = node
    while isinstance(cur, ast.Attribute):
        attrs.append(cur.attr)
        cur = cur.value
    if not isinstance(cur, ast.Name):
        return None
    return cur.id, attrs[::-1]


def violations(path: Path) -> list[Violation]:
    """Every layering violation of one file (module docstring)."""
    rel = path.relative_to(ROOT).as_posix()
    module = _module_name(path)
    own = _package(module)
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=rel)
    found: list[Violation] = []
    #: local name -> module, for names bound by imports of another package's modules
    bound: dict[str, str] = {}

    def check(target: str, line: int, names: tuple[str, ...] = ()) -> None:
        pkg = _package(target)
        if pkg in RANK and RANK[pkg] > RANK[own]:
            found.append(Violation(rel, line, target, f"{own} imports {target} (a layer above)"))
        if pkg == own or _is_stdlib(target):
            return
        private = [p for p in target.split(".") if _private(p)]
        private += [f"{target}.{n}" for n in names if _private(n)]
        for p in private:
            found.append(Violation(rel, line, target, f"imports the private {p} of {pkg}"))

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                check(alias.name, node.lineno)
                if _package(alias.name) != own:
                    if alias.asname:
                        bound[alias.asname] = alias.name
                    else:
                        bound[_package(alias.name)] = _package(alias.name)
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(node, module, path.name == "__init__.py")
            names = tuple(a.name for a in node.names)
            check(target, node.lineno, names)
            if _package(target) != own:
                for a in node.names:  # ``from X import mod`` may bind a module
                    bound[a.asname or a.name] = f"{target}.{a.name}"
        elif isinstance(node, ast.Call):
            target = _dynamic_target(node)
            if target:
                check(target, node.lineno)
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            chain = _attribute_chain(node)
            if chain is None or chain[0] not in bound:
                continue
            origin = bound[chain[0]]
            if _is_stdlib(origin) or _package(origin) == own:
                continue
            if any(_private(a) for a in chain[1]):
                dotted = ".".join([origin] + chain[1])
                found.append(
                    Violation(rel, node.lineno, origin, f"reads the private {dotted} of {origin}")
                )
    return sorted(set(found), key=lambda v: (v.line, v.what))


def _files() -> list[Path]:
    return sorted(f for pkg in LAYERS for f in (ROOT / pkg).rglob("*.py"))


def test_imports_flow_one_way_and_private_names_stay_home():
    found = [v for f in _files() for v in violations(f)]
    unexpected = [v for v in found if (v.file, v.module) not in EXCEPTIONS]
    assert not unexpected, "layering violations:\n" + "\n".join(map(str, unexpected))


def test_every_exception_still_applies():
    """An exception whose violation is gone (fixed, or the file moved) must be deleted."""
    found = {(v.file, v.module) for f in _files() for v in violations(f)}
    stale = [f"{file} -> {mod}" for file, mod in EXCEPTIONS if (file, mod) not in found]
    assert not stale, "delete these EXCEPTIONS entries: " + ", ".join(stale)


@pytest.mark.parametrize(
    ("file", "source", "expected"),
    [
        ("zmpbench/x.py", "import analysis.runs\n", ["zmpbench imports analysis.runs"]),
        ("zmpbench/x.py", "def f():\n    from paper_repro import fig2\n", ["paper_repro"]),
        ("generators/x.py", "from analysis import metrics\n", ["generators imports analysis"]),
        (
            "analysis/x.py",
            "import importlib\nimportlib.import_module('paper_repro.fig2')\n",
            ["analysis imports paper_repro.fig2"],
        ),  # fmt: skip
        (
            "analysis/x.py",
            "import importlib\nimportlib.import_module(f'paper_repro.{n}')\n",
            ["analysis imports paper_repro"],
        ),  # fmt: skip
        (
            "paper_repro/x.py",
            "from analysis.sweep import _auto\n",
            ["private analysis.sweep._auto"],
        ),
        ("paper_repro/x.py", "import analysis._hidden\n", ["private _hidden"]),
        ("analysis/x.py", "from zmpbench._core import a\n", ["private _core"]),
        (
            "analysis/x.py",
            "from zmpbench import sweep\nsweep._auto(1)\n",
            ["reads the private zmpbench.sweep._auto"],
        ),  # fmt: skip
        ("analysis/x.py", "import numpy as np\nnp._core\n", ["reads the private numpy._core"]),
        ("analysis/x.py", "from .sweep import _auto\nfrom . import _x\n", []),
        ("paper_repro/x.py", "from paper_repro._common import RC\nfrom analysis import cli\n", []),
        ("analysis/x.py", "from __future__ import annotations\nimport sys\nsys._getframe()\n", []),
    ],
)
def test_the_checker_finds_what_it_should(tmp_path, monkeypatch, file, source, expected):
    """The checker itself, on small sources (relative imports resolve inside the package)."""
    path = tmp_path / file
    path.parent.mkdir(parents=True)
    path.write_text(source)
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    got = [str(v) for v in violations(path)]
    assert len(got) == len(expected), got
    for text, want in zip(got, expected, strict=True):
        assert want in text and text.startswith(f"{file}:")
