"""The ``zmpbench.commands`` entry points of this checkout, when the installed metadata lacks them.

An editable install made before the group existed still imports this checkout's code but reads
the old ``entry_points.txt``; then :func:`analysis.cli.plugin_commands` would find no ``figures``.
This fixture gives it the entry points declared in ``pyproject.toml`` instead, so the tests run
the real plug-in (loaded by ``EntryPoint.load``). With current metadata (CI's fresh install) it
does nothing.
"""

from __future__ import annotations

import sys
from importlib.metadata import EntryPoint, EntryPoints, entry_points
from pathlib import Path

import pytest

import analysis.cli
import analysis.cli_plugins

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

PYPROJECT = Path(__file__).resolve().parents[2] / "pyproject.toml"


def declared_commands() -> dict[str, str]:
    """``zmpbench.commands`` as ``pyproject.toml`` declares it: name -> ``module:object``."""
    data = tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))
    return dict(data["project"]["entry-points"][analysis.cli.COMMANDS_GROUP])


@pytest.fixture(autouse=True)
def _commands_from_pyproject(monkeypatch):
    group = analysis.cli.COMMANDS_GROUP
    if {ep.name for ep in entry_points(group=group)} >= set(declared_commands()):
        return
    eps = EntryPoints(EntryPoint(n, v, group) for n, v in declared_commands().items())

    def patched(**kw):
        return eps if kw.get("group") == group else entry_points(**kw)

    monkeypatch.setattr(analysis.cli_plugins, "entry_points", patched)
