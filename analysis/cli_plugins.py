"""The subcommands other packages add to ``zmpbench``: the entry-point group
``zmpbench.commands`` (:data:`COMMANDS_GROUP`), whose entry point's name is the subcommand and
whose object is a :class:`Command`. Read here as :mod:`zmpbench.registry` reads
``zmpbench.generators``; no such package is imported (imports flow one way: zmpbench <-
generators <- analysis <- paper_repro). A plug-in that fails to load, is not a :class:`Command`
or takes a built-in subcommand's name is skipped with a warning naming it. The names are
importable from :mod:`analysis.cli` too.
"""

from __future__ import annotations

import argparse
import dataclasses
import warnings
from collections.abc import Callable
from importlib.metadata import entry_points

#: Entry-point group of the subcommands other packages add (module docstring).
COMMANDS_GROUP = "zmpbench.commands"
#: The subcommands of this module; a plug-in cannot replace them.
BUILTIN_COMMANDS = ("generators", "run", "compare", "sweep", "ladder", "robustness")


@dataclasses.dataclass(frozen=True)
class Command:
    """A subcommand a package adds to ``zmpbench`` (the object of a ``zmpbench.commands`` entry
    point; the entry point's name is the subcommand's).

    Attributes:
        help: one line for ``zmpbench --help``.
        description: the text of ``zmpbench <name> --help``.
        add_arguments: adds the subcommand's options to its parser (which already has ``--out``
            and ``--quiet``).
        run: runs the subcommand on the parsed arguments; returns the exit code. It may raise
            :class:`UsageError`, a ``ValidationError`` (exit code 2) or a ``ZmpBenchError``
            (exit code 1) like the built-in subcommands.
    """

    help: str
    description: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def plugin_commands() -> dict[str, Command]:
    """The subcommands of the ``zmpbench.commands`` entry points, by name, in name order.

    A plug-in that fails to load, is not a :class:`Command`, or takes a built-in subcommand's
    name is skipped with a warning (one broken plug-in must not take the command down).
    """
    out: dict[str, Command] = {}
    for ep in sorted(entry_points(group=COMMANDS_GROUP), key=lambda e: e.name):
        if ep.name in BUILTIN_COMMANDS:
            warnings.warn(f"command plug-in {ep.name!r} ({ep.value}) would replace the "
                          f"built-in subcommand; skipped", stacklevel=2)  # fmt: skip
            continue
        if ep.name in out:  # the same name from two installed distributions: the first wins
            continue
        try:
            cmd = ep.load()
        except Exception as exc:
            warnings.warn(f"command plug-in {ep.name!r} ({ep.value}) failed to load: "
                          f"{type(exc).__name__}: {exc}", stacklevel=2)  # fmt: skip
            continue
        if not isinstance(cmd, Command):
            warnings.warn(f"command plug-in {ep.name!r} ({ep.value}) is a "
                          f"{type(cmd).__name__}, not an analysis.cli.Command; skipped",
                          stacklevel=2)  # fmt: skip
            continue
        out[ep.name] = cmd
    return out
