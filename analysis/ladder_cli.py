"""``zmpbench ladder``: the speed ladder (:mod:`analysis.ladder`) from the command line.

Writes into ``--out`` (default ``results/ladder``): ``runs.jsonl`` (every run's row, as it
finishes: the same command resumes), ``results.csv`` / ``results.parquet`` (one row per rung run,
with the ``ladder.*`` columns) and ``report.md`` (:func:`analysis.ladder_report.ladder_markdown`).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from analysis import ladder
from analysis.cli_errors import EXIT_INTERRUPTED, EXIT_OK, option

HELP = "the speed ladder: faster and longer steps until each generator falls"
DESCRIPTION = (
    "Each generator (and --variant) in each feedback mode climbs two ladders from the paper's "
    "walk: the step duration down from 1.5 s (0.1 m steps) and the step length up from 0.1 m "
    "(1.5 s steps), double support = --ds-fraction x step duration; a chain stops at its first "
    "fall, IK stop or error. Writes runs.jsonl (resumable), results.csv/.parquet and report.md "
    "into --out (default results/ladder)."
)


def _floats(text: str | None, what: str) -> tuple[float, ...] | None:
    if text is None:
        return None
    from analysis.run_params import coerce

    return tuple(coerce(what, float, v.strip()) for v in text.split(",") if v.strip())


def add_arguments(sub: Any, parents: Sequence[argparse.ArgumentParser]) -> None:
    """The ``ladder`` subparser (``parents``: --out, --quiet and the executor options)."""
    p = sub.add_parser("ladder", parents=list(parents), help=HELP, description=DESCRIPTION)
    p.add_argument("-g", "--generators", default=None, metavar="A,B",
                   help="generator names (default: every registered one, the baseline too)")  # fmt: skip
    p.add_argument("--variant", action="append", default=[], metavar="GEN:NAME=V[;NAME=V]",
                   help="also climb GEN with these parameters, e.g. linear_mpc:zmp_margin=0.01; "
                   "repeatable")  # fmt: skip
    p.add_argument("-t", "--terrains", default="flat", metavar="A,B", help="default flat")
    p.add_argument("--modes", default=",".join(ladder.MODES), metavar="A,B",
                   help="feedback modes among open_loop, replan (where the generator can), "
                   "com_zmp (the stabilizer); default all")  # fmt: skip
    p.add_argument("--axes", default=",".join(ladder.AXES), metavar="A,B",
                   help="ladders: duration, length (default both)")  # fmt: skip
    p.add_argument("--durations", default=None, metavar="T1,T2",
                   help=f"the duration ladder's rungs [s], decreasing (default {ladder.DURATIONS})")  # fmt: skip
    p.add_argument("--lengths", default=None, metavar="L1,L2",
                   help=f"the length ladder's rungs [m], increasing (default {ladder.LENGTHS})")  # fmt: skip
    p.add_argument("--ds-fraction", default=str(ladder.DS_FRACTION), metavar="X",
                   help=f"double support / step duration (default {ladder.DS_FRACTION})")  # fmt: skip
    p.add_argument("--steps", default="6", metavar="N", help="forward steps per walk (default 6)")
    p.add_argument("--set", dest="walk_set", action="append", default=[], metavar="PATH=VALUE",
                   help="a walk setting of every rung, e.g. engine=mujoco; repeatable")  # fmt: skip


def config_from_args(args: argparse.Namespace) -> ladder.LadderConfig:
    """The :class:`~analysis.ladder.LadderConfig` of the parsed options (errors name them)."""
    from analysis.cli_inputs import choose_names
    from analysis.run_params import coerce, known_terrains
    from analysis.sweep_grid import parse_assignment, parse_generator_params, sim_setting_types
    from zmpbench.registry import list_generators
    from zmpbench.sim.settings import WalkSettings

    with option("--generators"):
        gens = choose_names(args.generators, list_generators(), "generators")
    extra = []
    for item in args.variant:
        with option("--variant"):
            extra.append(parse_generator_params(item, "--variant"))
    with option("--variant" if extra else "--generators"):
        variants = ladder.variants(gens, extra)
    terrains = choose_names(args.terrains, known_terrains(), "terrains")
    with option("--modes"):
        modes = choose_names(args.modes, list(ladder.MODES), "modes")
    with option("--axes"):
        axes = choose_names(args.axes, list(ladder.AXES), "axes")
    kw: dict[str, Any] = {}
    for opt, name in (("--durations", "durations"), ("--lengths", "lengths")):
        with option(opt):
            values = _floats(getattr(args, name), name)
        if values is not None:
            kw[name] = values
    with option("--ds-fraction"):
        kw["ds_fraction"] = coerce("ds_fraction", float, args.ds_fraction)
    with option("--steps"):
        kw["n_steps"] = coerce("n_steps", int, args.steps)
    types = sim_setting_types()
    sim_over = {}
    for item in args.walk_set:
        with option("--set"):
            name, value = parse_assignment(item, "--set")
            if name not in types:
                raise ladder.ParameterError("--set", name, "a WalkSettings path")
            sim_over[name] = coerce(name, types[name], value)
    with option("--set"):
        sim = WalkSettings().replace(sim_over)
    opts = {"durations": "--durations", "lengths": "--lengths", "ds_fraction": "--ds-fraction",
            "n_steps": "--steps", "modes": "--modes", "axes": "--axes"}  # fmt: skip
    try:
        return ladder.LadderConfig(variants=variants, modes=tuple(modes),
                                   terrains=tuple(terrains), axes=tuple(axes), sim=sim,
                                   **kw)  # fmt: skip
    except ladder.ParameterError as exc:
        name = exc.name.removeprefix("len(").removesuffix(")")
        if getattr(exc, "option", None) is None and name in opts:
            exc.option = opts[name]  # type: ignore[attr-defined]
        raise


def _max_runs(args: argparse.Namespace) -> int:
    from analysis.sweep_grid import MAX_RUNS, check_max_runs

    return MAX_RUNS if args.max_runs is None else check_max_runs(args.max_runs, "--max-runs")


def cmd_ladder(args: argparse.Namespace, argv: Sequence[str]) -> int:
    """Climb, write the tables and the report, print the fastest-walk tables."""
    from analysis.cli_inputs import made_out
    from analysis.ladder_report import ladder_markdown
    from analysis.sweep import JOURNAL, read_journal, write_tables
    from analysis.sweep_executors import check_scheduler, check_workers, make_executor

    config = config_from_args(args)
    limit = _max_runs(args)
    rungs = max(len(config.durations) if "duration" in config.axes else 0,
                len(config.lengths) if "length" in config.axes else 0)  # fmt: skip
    if len(config.chains()) * rungs > limit:
        raise ladder.ParameterError(
            "--max-runs", limit, f"at least {len(config.chains()) * rungs} runs: "
            f"{len(config.chains())} chains x {rungs} rungs (or fewer generators, modes, rungs)",
        )  # fmt: skip
    if args.workers is not None:
        check_workers(args.workers)
    if args.scheduler is not None:
        check_scheduler(args.scheduler)
    with made_out(args.out or Path("results/ladder")) as out:
        with option("--scheduler" if args.scheduler is not None else "--executor"):
            executor = make_executor(args.executor, args.workers, args.scheduler)

    def say(k: int, n: int) -> None:
        if not args.quiet:
            print(f"rung {k}: {n} runs on {executor.name} ({executor.workers} workers)")

    try:
        rows = ladder.climb(config, out, executor, progress=not args.quiet and None,
                            on_wave=say)  # fmt: skip
    except KeyboardInterrupt:
        n = len(read_journal(out / JOURNAL))
        print(f"zmpbench: interrupted; {n} finished runs kept in {out}/{JOURNAL}; run the same "
              "command again to resume", file=sys.stderr)  # fmt: skip
        return EXIT_INTERRUPTED
    finally:
        executor.close()
    write_tables(rows, out)  # every rung's row (each wave wrote only its own)
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    setup = [
        f"command: `zmpbench {' '.join(argv)}`",
        f"engine: {config.sim.engine}; {config.n_steps} forward steps and a closing step per "
        f"walk; double support = {config.ds_fraction:g} x step duration",
        f"executor: {executor.name}, {executor.workers} workers; load average at the end: {load}",
    ]
    report = ladder_markdown(rows, setup=setup)
    (out / "report.md").write_text(report)
    if not args.quiet:
        print(report)
    return EXIT_OK
