"""``zmpbench robustness``: the push-recovery study (:mod:`analysis.robustness`) from a preset,
with fields overridden on the command line; resumable (run it again on the same ``--out`` to
finish an interrupted study: the cells done are skipped)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from analysis.cli import EXIT_OK, Command


def _list(text: str | None, kind: type = str) -> tuple | None:
    if text is None:
        return None
    items = [s.strip() for s in text.split(",") if s.strip()]
    if kind is float:
        from zmpbench.errors import ParameterError

        try:
            return tuple(float(s) for s in items)
        except ValueError:
            raise ParameterError("--directions", text, "comma-separated angles [deg]") from None
    return tuple(items)


def _number(flag: str, text: str) -> float:
    from zmpbench.errors import ParameterError

    try:
        return float(text)
    except ValueError:
        raise ParameterError(flag, text, "a number") from None


def _param(item: str) -> tuple[str, tuple[tuple[str, Any], ...]]:
    """``--param GEN:NAME=V[;NAME=V]`` as ``(GEN, ((NAME, V), ...))`` (values parsed as the
    command line's other assignments are)."""
    from analysis.sweep_grid import parse_generator_params

    gen, params = parse_generator_params(item, "--param")
    return gen, tuple(params.items())


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", default="ci", choices=("ci", "full"),
                   help="ci: a few standing cells (tests); full: the issue's table (default ci)")  # fmt: skip
    p.add_argument("-g", "--generators", default=None, metavar="A,B")
    p.add_argument("--modes", default=None, metavar="open_loop,replan,stabilizer,replan_clamp")
    p.add_argument("-t", "--terrains", default=None, metavar="standing,flat,...")
    p.add_argument("--phases", default=None, metavar="double_support,early_single,...")
    p.add_argument("--directions", default=None, metavar="0,45,...", help="push directions [deg]")
    p.add_argument("--bracket", default=None, metavar="LOW,HIGH", help="bisection bracket [N s]")
    p.add_argument("--search", default=None, choices=("guided", "bisection"),
                   help="guided: from the cell's bound x --guess-factor, galloping by "
                   "--gallop-ratio (default); bisection: plain, from the bracket's ends")  # fmt: skip
    p.add_argument("--guess-factor", default=None, metavar="F",
                   help="guided search's first impulse = F x the impulsive bound (default 1)")  # fmt: skip
    p.add_argument("--gallop-ratio", default=None, metavar="R",
                   help="guided search's gallop step, a ratio > 1 (default 1.19)")  # fmt: skip
    p.add_argument("--engine", default=None, choices=("pybullet", "mujoco"))
    p.add_argument("--stabilizer", default=None, metavar="NAME",
                   help="the stabilizer of mode stabilizer (default com_zmp)")  # fmt: skip
    p.add_argument("--param", action="append", default=[], metavar="GEN:NAME=V[;NAME=V]",
                   help="build generator GEN with these parameters (repeatable), e.g. "
                   "linear_mpc:zmp_margin=0.01")  # fmt: skip
    p.add_argument("--no-random", action="store_true", help="skip the random disturbance sets")
    p.add_argument("--executor", choices=("serial", "process", "dask"), default="process")
    p.add_argument("--workers", type=int, default=None, metavar="N")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler")


def config_from(args: argparse.Namespace) -> Any:
    from analysis.robustness.cells import preset

    changes: dict[str, Any] = {}
    for name in ("generators", "modes", "terrains", "phases"):
        v = _list(getattr(args, name))
        if v is not None:
            changes[name] = v
    if args.directions is not None:
        changes["directions"] = _list(args.directions, float)
    if args.bracket is not None:
        b = _list(args.bracket, float)
        changes["bracket"] = b
    if args.engine is not None:
        changes["engine"] = args.engine
    if args.stabilizer is not None:
        changes["stabilizer"] = args.stabilizer
    if args.param:
        changes["generator_params"] = tuple(_param(item) for item in args.param)
    if args.search is not None:
        changes["search"] = args.search
    for name in ("guess_factor", "gallop_ratio"):
        text = getattr(args, name)
        if text is not None:
            changes[name] = _number(f"--{name.replace('_', '-')}", text)
    if args.no_random:
        changes["random"] = None
    return preset(args.preset, **changes)


def run(args: argparse.Namespace) -> int:
    from analysis.robustness.runner import run_study
    from analysis.sweep_executors import check_workers, make_executor

    config = config_from(args)
    workers = None if args.workers is None else check_workers(args.workers)
    out = Path(args.out or "results/robustness")
    executor = make_executor(args.executor, workers, args.scheduler)
    try:
        outcome = run_study(config, out, executor, progress=not args.quiet and None)
    finally:
        executor.close()
    if not args.quiet:
        print(f"robustness: {outcome.executed} cells run, {outcome.skipped} found done; "
              f"written to {out}/ (bisection.csv/.parquet, random.csv/.parquet, report.md)")  # fmt: skip
    return EXIT_OK


ROBUSTNESS = Command(
    help="push-recovery study: largest impulse survived per generator, mode, terrain, "
    "direction and phase, against the ankle-strategy bound",
    description=__doc__,
    add_arguments=add_arguments,
    run=run,
)
