"""The ``zmpbench`` command: list generators, run one, compare many, sweep a grid, and the
subcommands other packages add (``zmpbench figures``, from :mod:`paper_repro.commands`).

``zmpbench generators | run | compare | sweep | ladder | robustness | figures`` (``python -m analysis`` is the same);
``zmpbench <command> --help`` documents each, ``docs/cli.md`` gives examples.

**Plug-in subcommands.** A package above ``analysis`` adds a subcommand through the entry-point
group ``zmpbench.commands`` (:data:`COMMANDS_GROUP`): the entry point's name is the subcommand,
its object a :class:`Command`. This module reads the group, as :mod:`zmpbench.registry` reads
``zmpbench.generators``, and imports no such package: imports flow one way
(zmpbench <- generators <- analysis <- paper_repro). A plug-in that fails to load, or whose name
is a built-in subcommand's, is skipped with a warning naming it.

Exit codes: 0 success (a fall or an IK stop is a result, not a failure), 2 a usage or parameter
error (one line naming the option, the value and what is accepted; no traceback, no output
written), 1 a failure of a valid run (a solver failure, a figure script failed, a full disk: one
line; the files written are whole), 130 interrupted (Ctrl-C; every finished run is kept and the
same command resumes). ``docs/bad-input.md`` lists the checks and the caps.

This module holds the subcommands and the entry point :func:`main`; the checks of the inputs are
in :mod:`analysis.cli_inputs`, the parser in :mod:`analysis.cli_parser`, the errors and exit codes
in :mod:`analysis.cli_errors`, the plug-in subcommands in :mod:`analysis.cli_plugins` (their
names are importable from here too).
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path
from typing import Any

from analysis import jsonio
from analysis.cli_errors import (  # noqa: F401  (re-exported: the names of analysis.cli)
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    MAX_MESSAGE_CHARS,
    USAGE_ERRORS,
    UsageError,
    error_line,
    one_line,
    option,
)
from analysis.cli_inputs import (  # noqa: F401  (re-exported)
    MAX_PARAMS_FILE_BYTES,
    PARTS,
    PLAN_OPTIONS,
    SIM_OPTIONS,
    _check_gui,
    _check_video,
    _dotted,
    _Inputs,
    _inputs,
    _walk_options,
    check_out,
    choose_names,
    load_params_file,
    made_out,
)
from analysis.cli_parser import _Parser, _parser  # noqa: F401  (re-exported)
from analysis.cli_plugins import (  # noqa: F401  (re-exported)
    BUILTIN_COMMANDS,
    COMMANDS_GROUP,
    Command,
    plugin_commands,
)
from analysis.ladder_cli import cmd_ladder
from zmpbench.errors import ZmpBenchError

#: Set to 1 to see the traceback of an unexpected error (a bug) instead of its one line.
TRACEBACK_ENV = "ZMPBENCH_TRACEBACK"


def _say(args: argparse.Namespace, text: str) -> None:
    if not args.quiet:
        print(text)


def _command_line(argv: Sequence[str]) -> str:
    return "zmpbench " + " ".join(shlex.quote(a) for a in argv)


# -- commands -------------------------------------------------------------------------------------
def cmd_generators(args: argparse.Namespace) -> int:
    from analysis.run_params import known_terrains, parameter_types
    from zmpbench.registry import generator_class, list_generators

    out: dict[str, Any] = {"generators": {}, "terrains": known_terrains()}
    for name in list_generators():
        cls = generator_class(name)
        doc = (cls.__doc__ or "").strip().splitlines()
        types_ = parameter_types(name)
        out["generators"][name] = {
            "class": f"{cls.__module__}.{cls.__qualname__}",
            "summary": doc[0] if doc else "",
            "parameters": {
                k: {"type": _type_text(types_[k]), "default": v}
                for k, v in cls.parameters().items()
            },
        }
    if args.json:
        print(jsonio.dumps(out, indent=1))
        return EXIT_OK
    for name, info in out["generators"].items():
        print(f"{name}  ({info['class']})")
        if info["summary"]:
            print(f"    {info['summary']}")
        for k, p in info["parameters"].items():
            print(f"    {k}: {p['type']} = {p['default']!r}")
        print()
    print(f"terrains: {', '.join(out['terrains'])}")
    return EXIT_OK


def _type_text(tp: Any) -> str:
    return tp.__name__ if isinstance(tp, type) else str(tp).replace("typing.", "")


def cmd_run(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from analysis.run_params import check_terrain, split_params
    from analysis.run_spec import RunSpec
    from analysis.runs import BAD_INPUT_ERRORS, build_plan, execute_with_traces
    from analysis.sweep import table_bytes, write_traces
    from analysis.sweep_grid import parse_assignment, parse_terrain_value
    from analysis.tables import atomic_write_bytes, atomic_write_text
    from zmpbench.registry import generator_class

    with option("GENERATOR"):
        generator_class(args.generator)  # UnknownGeneratorError lists the known ones
    mode = args.mode or "sim"
    _check_gui(args, mode)
    video = _check_video(args, mode)
    with option("--terrain"):
        check_terrain(args.terrain)
    out = check_out(args.out or Path("results/run"))
    inp = _inputs(args, [args.generator], args.shape)
    params = split_params([args.generator], inp.params)[args.generator]
    tparams: dict[str, Any] = {}
    with option("--terrain-param"):
        for t in args.terrain_param:
            k, v = parse_assignment(t, "--terrain-param")
            tparams[k] = parse_terrain_value(v, f"--terrain-param {k}")
        if tparams:
            from zmpbench.terrain import get_terrain

            get_terrain(args.terrain, **tparams)  # its parameters checked by the terrain
    with option("--plan-file", args._sources):
        spec = RunSpec.make(
            args.generator,
            params,
            terrain=args.terrain,
            terrain_params=tparams,
            plan=inp.plan,
            mode=mode,
            seed=args.seed,
            sim=inp.sim,
            plan_file=args.plan_file,
        )
    with option(_walk_options(args), args._sources):
        build_plan(spec)  # a plan the settings cannot make is a usage error, before any work
    with made_out(out) as out:
        # a bad value found only by the run (a typed error) is exit code 2, and writes nothing
        with option(_walk_options(args), args._sources):
            row, traces = execute_with_traces(
                spec, gui=args.gui, reraise=BAD_INPUT_ERRORS, video=video
            )
    record = dict(row)
    if mode == "sim":  # every run records the settings it used and the versions it ran on
        from analysis.runs import walk_settings
        from zmpbench.sim.walk import versions

        record["settings"] = walk_settings(spec).to_dict()
        record["versions"] = versions(spec.sim.engine)
    # everything serialised first: a row that cannot be written writes no file
    run_json = jsonio.dumps(record, indent=1) + "\n"
    tables = table_bytes([row])
    atomic_write_text(out / "run.json", run_json)
    for name, data in tables.items():
        atomic_write_bytes(out / name, data)
    figs: list[str] = []
    strips: list[tuple[str, str]] = []
    if traces is not None:
        write_traces(out, row["key"], traces)
        if not args.no_plots:
            from analysis.plots import terrain_overlays
            from analysis.strips import write_strips

            figs = [p.name for p in terrain_overlays([row], {row["key"]: traces}, out)]
            strips = write_strips([row], {row["key"]: traces}, out)
    from analysis.metric_defs import names
    from analysis.report import outcome, write_report

    write_report([row], out / "report.md", title=f"zmpbench run: {args.generator}",
                 command=_command_line(argv), figures=figs, metrics=inp.metrics,
                 strips=strips)  # fmt: skip
    if row["status"] == "error":
        print(f"zmpbench run: failed: {one_line(row['error'])} (the row: {out / 'run.json'})",
              file=sys.stderr)  # fmt: skip
        return EXIT_FAILURE
    if not args.quiet:
        print(f"{args.generator} on {args.terrain} ({mode}): {outcome(row)}")
        for k in inp.metrics or names(view="cli"):
            if row.get(k) is not None:
                print(f"  {k} = {row[k]:.6g}")
        print(f"written to {out}/ (run.json, results.csv, results.parquet, report.md)")
        if video is not None:
            print(f"video: {video.path}")
    return EXIT_OK


def _many(
    args: argparse.Namespace,
    argv: Sequence[str],
    specs: list,
    out: Path,
    title: str,
    metrics: list[str] | None = None,
) -> int:
    from analysis.report import write_report
    from analysis.runs import execute_with_traces, execute_with_video
    from analysis.sweep import read_traces, run_sweep
    from analysis.sweep_executors import check_scheduler, check_workers, make_executor

    workers = args.workers
    if workers is not None:
        check_workers(workers)
    if args.scheduler is not None:
        check_scheduler(args.scheduler)  # the form only; connecting comes below
    with made_out(out) as out:
        with option("--scheduler" if args.scheduler is not None else "--executor"):
            executor = make_executor(args.executor, workers, args.scheduler)
    _say(args, f"{len(specs)} runs on {executor.name} ({executor.workers} workers) -> {out}/")
    try:
        run = execute_with_traces
        if getattr(args, "videos", False):
            (out / "videos").mkdir(exist_ok=True)
            run = partial(execute_with_video, folder=str(out / "videos"))
        outcome = run_sweep(specs, out, executor, run=run, progress=not args.quiet and None)
    except KeyboardInterrupt:
        from analysis.sweep import JOURNAL, read_journal

        n = len(read_journal(out / JOURNAL))
        print(
            f"zmpbench: interrupted; {n} finished runs kept in {out}/{JOURNAL}; run the same "
            "command again to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    finally:
        executor.close()
    rows = outcome.rows
    figs: list[str] = []
    strips: list[tuple[str, str]] = []
    if not args.no_plots:
        from analysis.plots import metric_panels, terrain_overlays
        from analysis.report import varying_columns
        from analysis.strips import write_strips

        traces = {r["key"]: t for r in rows if (t := read_traces(out, r["key"])) is not None}
        figs = [p.name for p in terrain_overlays(rows, traces, out, varying_columns(rows))]
        panel = metric_panels(rows, out, metrics)
        if panel is not None:
            figs.append(panel.name)
        strips = write_strips(rows, traces, out)
    report = write_report(rows, out / "report.md", title=title, command=_command_line(argv),
                          executor=f"{executor.name}, {executor.workers} workers",
                          figures=figs, metrics=metrics, strips=strips)  # fmt: skip
    _say(args, f"{outcome.executed} runs executed, {outcome.skipped} found done; "
               f"{report}, {out / 'results.csv'}, {out / 'results.parquet'}")  # fmt: skip
    errors = [r for r in rows if r.get("status") == "error"]
    if errors:
        from analysis.runs import is_bad_input

        bad = [r for r in errors if is_bad_input(r.get("error"))]
        first = (bad or errors)[0]
        kind = "refused a value" if bad else "failed"
        print(f"zmpbench {args.command}: {len(errors)} of {len(rows)} runs failed ({len(bad)} "
              f"{kind}; first: run {first['key']} ({first['generator']}): "
              f"{one_line(str(first['error']), 400)}); every row is in {out / 'results.csv'}",
              file=sys.stderr)  # fmt: skip
        return EXIT_USAGE if bad else EXIT_FAILURE
    if not args.quiet:
        from analysis.report import claims
        from analysis.tables import to_markdown

        print(to_markdown(claims(rows), ["claim", "scope", "holds", "evidence"]))
    return EXIT_OK


def _max_runs(args: argparse.Namespace) -> int:
    from analysis.sweep_grid import MAX_RUNS, check_max_runs

    if args.max_runs is None:
        return MAX_RUNS
    return check_max_runs(args.max_runs, "--max-runs")


def cmd_compare(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from analysis.run_params import known_terrains
    from analysis.run_spec import SHAPES
    from analysis.sweep_grid import grid_specs
    from zmpbench.registry import list_generators

    with option("--generators"):
        gens = choose_names(args.generators, list_generators(), "generators")
    terrains = choose_names(args.terrains, known_terrains(), "terrains")
    shapes = choose_names(args.shapes, list(SHAPES), "shapes")
    mode = args.mode or "sim"
    if args.videos and mode != "sim":
        raise UsageError("--videos records the PyBullet walks: use it with --mode sim")
    max_runs = _max_runs(args)
    out = check_out(args.out or Path("results/compare"))
    inp = _inputs(args, gens, None)
    with option(_walk_options(args), args._sources):
        specs = grid_specs(gens, terrains, {"shape": shapes}, plan=inp.plan, sim=inp.sim,
                           params=inp.params, mode=mode, seed=args.seed,
                           max_runs=max_runs)  # fmt: skip
    return _many(args, argv, specs, out, "zmpbench comparison", inp.metrics)


def cmd_sweep(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from analysis.run_params import known_terrains
    from analysis.sweep_grid import grid_specs, parse_grid
    from zmpbench.registry import list_generators

    with option("--generators"):
        gens = choose_names(args.generators, list_generators(), "generators")
    terrains = choose_names(args.terrains, known_terrains(), "terrains")
    grid = parse_grid(args.grid)
    if not grid:
        raise UsageError("sweep: give at least one --grid AXIS=V1,V2 (see zmpbench sweep --help)")
    mode = args.mode or "model"
    max_runs = _max_runs(args)
    out = check_out(args.out or Path("results/sweep"))
    inp = _inputs(args, gens, args.shape)
    for axis in grid:  # an error of a grid value names its axis
        where = f"--grid {axis}"
        name = axis.split(".", 1)[1] if axis.startswith(("sim.", "param.", "terrain.")) else axis
        args._sources.update({axis: where, name: where, f"plan.{axis}": where})
        if axis.startswith("param."):
            args._sources.update({f"{g}.{name}": where for g in gens})
    with option("--grid", args._sources):
        specs = grid_specs(gens, terrains, grid, plan=inp.plan, sim=inp.sim, params=inp.params,
                           mode=mode, seed=args.seed, max_runs=max_runs)  # fmt: skip
    return _many(args, argv, specs, out, "zmpbench sweep", inp.metrics)


# -- entry point ----------------------------------------------------------------------------------
def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``zmpbench`` command with ``argv`` (default ``sys.argv[1:]``); returns the exit
    code (0 success, 1 failure, 2 usage or parameter error, 130 interrupted).

    Every error is one line on stderr, never a traceback: a bad input (a :data:`USAGE_ERRORS`
    one, wherever raised, or an argparse error) exit code 2; a zmpbench error of a valid run, an
    error writing the results (a full disk) or an unexpected error exit code 1 (set
    ``ZMPBENCH_TRACEBACK=1`` to see the traceback of the last)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    from analysis.robustness.command import ROBUSTNESS

    plugins = {"robustness": ROBUSTNESS, **plugin_commands()}
    parser = _parser(plugins)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or an argparse usage error (2)
        return int(exc.code or 0)
    commands: dict[str, Callable[[], int]] = {
        "generators": partial(cmd_generators, args),
        "run": partial(cmd_run, args, argv),
        "compare": partial(cmd_compare, args, argv),
        "sweep": partial(cmd_sweep, args, argv),
        "ladder": partial(cmd_ladder, args, argv),
    }
    commands.update({name: partial(cmd.run, args) for name, cmd in plugins.items()})
    try:
        if getattr(args, "out", None) is not None:
            check_out(args.out)  # a file or an unwritable place: refused before any work
        return commands[args.command]()
    except USAGE_ERRORS as exc:
        print(error_line(args.command, exc, args), file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("zmpbench: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # e.g. `zmpbench generators | head`: stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_FAILURE
    except ZmpBenchError as exc:
        print(one_line(f"zmpbench {args.command}: failed: {exc}"), file=sys.stderr)
        return EXIT_FAILURE
    except OSError as exc:  # writing the results: a full disk, a folder removed meanwhile
        print(one_line(f"zmpbench {args.command}: failed: {exc}"), file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # a bug: one line, the traceback on request
        if os.environ.get(TRACEBACK_ENV):
            raise
        print(one_line(f"zmpbench {args.command}: failed: internal error {type(exc).__name__}: "
                       f"{exc} (a bug; {TRACEBACK_ENV}=1 shows the traceback)"),
              file=sys.stderr)  # fmt: skip
        return EXIT_FAILURE
