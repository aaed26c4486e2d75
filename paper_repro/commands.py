"""``zmpbench figures``: every paper figure, as a subcommand the ``zmpbench`` command loads.

:data:`FIGURES` is registered under the entry-point group ``zmpbench.commands``
(``pyproject.toml``), which :mod:`analysis.cli` reads: ``analysis`` does not import
``paper_repro``, this package adds itself to the command.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import pkgutil
import re
import sys
from pathlib import Path
from typing import Any

import paper_repro
from analysis.cli import EXIT_FAILURE, EXIT_OK, Command, choose_names, made_out, one_line, option


def figure_modules() -> list[str]:
    """Names of the ``paper_repro.figN`` modules, in figure order."""
    names = [m.name for m in pkgutil.iter_modules(paper_repro.__path__)]
    figs = [n for n in names if re.fullmatch(r"fig\d+", n)]
    return sorted(figs, key=lambda n: int(n[3:]))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--only`` and ``--generator`` (``--out`` and ``--quiet`` come with every subcommand)."""
    parser.add_argument("--only", default=None, metavar="fig2,fig8", help="only these figures")
    parser.add_argument("--generator", default=None,
                        help="generator of the simulated figures (those that take --generator)")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Run each chosen ``paper_repro.figN`` in order into ``--out`` (default ``figures/``); a
    failing figure is reported and the others still run (exit code 1)."""
    chosen = choose_names(args.only, figure_modules(), "only")
    if args.generator is not None:
        from zmpbench.registry import generator_class

        with option("--generator"):
            generator_class(args.generator)  # UnknownGeneratorError lists the known ones
    with made_out(args.out or Path("figures")) as out:
        pass  # refused here (exit code 2) if it cannot be written
    failed = []
    for name in chosen:
        mod = importlib.import_module(f"paper_repro.{name}")
        fig_argv = ["--out", str(out)]
        if args.generator is not None and "--generator" in (mod.__doc__ or ""):
            fig_argv += ["--generator", args.generator]
        if not args.quiet:
            print(f"{name}: python -m paper_repro.{name} {' '.join(fig_argv)}")
        sink: Any = io.StringIO() if args.quiet else contextlib.nullcontext()
        try:
            with contextlib.redirect_stdout(sink) if args.quiet else sink:
                mod.main(fig_argv)
        except (Exception, SystemExit) as exc:  # one failing figure must not hide the others
            failed.append(name)
            print(one_line(f"zmpbench figures: {name} failed: {type(exc).__name__}: {exc}"),
                  file=sys.stderr)  # fmt: skip
    if failed:
        return EXIT_FAILURE
    if not args.quiet:
        print(f"{len(chosen)} figures written to {out}/")
    return EXIT_OK


FIGURES = Command(
    help="every paper figure (paper_repro.figN)",
    description="Run each paper_repro.figN script that exists, in order, into --out "
    "(default figures/).",
    add_arguments=add_arguments,
    run=run,
)
