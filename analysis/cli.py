"""The ``zmpbench`` command: list generators, run one, compare many, sweep a grid, and the
subcommands other packages add (``zmpbench figures``, from :mod:`paper_repro.commands`).

``zmpbench generators | run | compare | sweep | figures`` (``python -m analysis`` is the same);
``zmpbench <command> --help`` documents each, ``docs/cli.md`` gives examples.

**Plug-in subcommands.** A package above ``analysis`` adds a subcommand through the entry-point
group ``zmpbench.commands`` (:data:`COMMANDS_GROUP`): the entry point's name is the subcommand,
its object a :class:`Command`. This module reads the group, as :mod:`zmpbench.registry` reads
``zmpbench.generators``, and imports no such package: imports flow one way
(zmpbench <- generators <- analysis <- paper_repro). A plug-in that fails to load, or whose name
is a built-in subcommand's, is skipped with a warning naming it.

Exit codes: 0 success (a fall is a result, not a failure), 2 a usage or parameter error (the
message names the value and its accepted range; no traceback), 1 a failure (a run raised a
zmpbench error such as a solver failure, a figure script failed), 130 interrupted (Ctrl-C; every
finished run is kept and the same command resumes).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import shlex
import sys
import typing
import warnings
from collections.abc import Callable, Sequence
from functools import partial
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from analysis import jsonio
from zmpbench.errors import UnknownGeneratorError, UnknownNameError, ValidationError, ZmpBenchError

EXIT_OK, EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
#: Entry-point group of the subcommands other packages add (module docstring).
COMMANDS_GROUP = "zmpbench.commands"
#: The subcommands of this module; a plug-in cannot replace them.
BUILTIN_COMMANDS = ("generators", "run", "compare", "sweep")
PLAN_OPTIONS = {
    # option -> (PlanSettings field, help)
    "--steps": ("n_steps", "forward steps (a closing step follows; default 10)"),
    "--step-length": ("step_length", "step length [m] (default 0.1, the paper's)"),
    "--step-width": ("step_width", "lateral foot spacing [m] (default 0.078, the hip spacing)"),
    "--step-duration": ("step_duration", "step duration DSP + SSP [s] (default 1.5)"),
    "--dsp-duration": (
        "dsp_duration",
        "fixed double support [s] (default: the shortest for --max-jerk, Eqs. 9-12)",
    ),
    "--max-jerk": ("max_jerk", "CoM jerk bound [m/s^3] for the DSPs (default 20)"),
    "--max-com-speed": ("max_com_speed", "CoM speed in Eq. 9 [m/s] (default 0.2)"),
    "--dt": ("dt", "generator sampling period [s] (default 0.05, the paper's)"),
    "--com-height": (
        "com_height",
        "LIPM height H [m] (default: the HOAP-2 walking CoM height, 0.2363 m)",
    ),
    "--initial-rest": ("initial_rest", "standing before the walk [s] (default 1)"),
    "--final-rest": ("final_rest", "standing after the walk [s] (default 1)"),
}
SIM_OPTIONS = {
    "--physics-dt": ("physics_dt", "PyBullet step [s] (default 0.001)"),
    "--swing-height": ("swing_height", "swing-foot clearance [m] (default 0.02)"),
    "--sensor-noise": ("sensor_noise_n", "force-sensor noise std [N], seeded (default 0)"),
}


class UsageError(ZmpBenchError):
    """A command-line mistake that no parameter check covers (exit code 2)."""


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


# -- parsers --------------------------------------------------------------------------------------
def _parser(plugins: dict[str, Command] | None = None) -> argparse.ArgumentParser:
    from zmpbench import __version__

    ap = argparse.ArgumentParser(
        prog="zmpbench",
        description="Humanoid walking pattern generators side by side (seed paper: "
        "convolution-sum walking patterns for uneven terrain).",
        epilog="Exit codes: 0 success (a fall is a result), 1 failure, 2 usage or parameter "
        "error, 130 interrupted. See docs/cli.md.",
    )
    ap.add_argument("--version", action="version", version=f"zmpbench {__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", required=True)

    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--out", type=Path, help="output folder")
    common.add_argument("--quiet", action="store_true", help="no progress bar, no summary")

    g = sub.add_parser(
        "generators",
        parents=[common],
        help="list the registered generators, their parameters and defaults",
        description="The generator registry: each generator's parameters (type, default), "
        "and the known terrains.",
    )
    g.add_argument("--json", action="store_true", help="print JSON instead of text")

    walk = argparse.ArgumentParser(add_help=False)
    wg = walk.add_argument_group("the walk")
    for opt, (_, text) in PLAN_OPTIONS.items():
        wg.add_argument(opt, dest=f"plan_{PLAN_OPTIONS[opt][0]}", metavar="X", help=text)
    for opt, (_, text) in SIM_OPTIONS.items():
        wg.add_argument(opt, dest=f"sim_{SIM_OPTIONS[opt][0]}", metavar="X", help=text)
    wg.add_argument("--mode", choices=("model", "sim"), default=None,
                    help="sim: walk the PyBullet HOAP-2; model: the generator on its LIPM only")  # fmt: skip
    wg.add_argument("--seed", type=int, default=0, help="seed of every run (default 0)")
    sg = walk.add_argument_group(
        "walk settings (docs/cli.md: any WalkSettings path, e.g. swing.height, feedback.mode)"
    )
    sg.add_argument("--set", dest="walk_set", action="append", default=[], metavar="PATH=VALUE",
                    help="a walk setting by dotted path (timing.physics_dt=0.002, "
                    "feedback.mode=replan, swing.window=0.1,0.2); repeatable; --mode sim")  # fmt: skip
    pg = walk.add_argument_group("generator parameters")
    pg.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                    help="a generator parameter (NAME, or GENERATOR.NAME for one generator); "
                    "repeatable")  # fmt: skip
    pg.add_argument("--params-file", type=Path, metavar="FILE",
                    help="parameters from TOML or YAML: top-level NAME = VALUE, "
                    "[GENERATOR] tables, [plan], [walk] (walk settings; [sim] is read "
                    "as [walk]) and [report] tables")  # fmt: skip
    pg.add_argument("--metrics", default=None, metavar="A,B",
                    help="metrics of the report's table, the panels and the summary printed "
                    "(registered names, docs/cli.md; default: the registry's)")  # fmt: skip

    execs = argparse.ArgumentParser(add_help=False)
    eg = execs.add_argument_group("where the runs execute")
    eg.add_argument("--executor", choices=("serial", "process", "dask"), default="process",
                    help="serial, a local process pool (default) or Dask")  # fmt: skip
    eg.add_argument("--workers", type=int, default=None, metavar="N",
                    help="processes of the local pool (default: one per core)")  # fmt: skip
    eg.add_argument("--scheduler", metavar="ADDRESS",
                    help="a Dask scheduler address, e.g. tcp://10.0.0.1:8786 (implies dask)")  # fmt: skip
    eg.add_argument("--no-plots", action="store_true", help="skip the figures")

    r = sub.add_parser(
        "run",
        parents=[common, walk],
        help="one generator on one terrain, in PyBullet or model-only",
        description="Run one generator on one terrain and write run.json, results.csv/.parquet, "
        "report.md and an overlay plot into --out (default results/run).",
    )
    r.add_argument("generator", help="a registered generator (see `zmpbench generators`)")
    r.add_argument("--terrain", default="flat", help="terrain name (default flat)")
    r.add_argument("--terrain-param", action="append", default=[], metavar="NAME=VALUE",
                   help="a terrain parameter; repeatable")  # fmt: skip
    r.add_argument("--plan-file", type=Path, default=None, metavar="FILE",
                   help="walk the footsteps and timing of a plan file (YAML, JSON or TOML; "
                   "docs/plans.md) instead of the walk options")  # fmt: skip
    r.add_argument("--shape", default=None, help="ZMP transfer: linear (default), switch, "
                   "cosine, quintic")  # fmt: skip
    r.add_argument("--gui", action="store_true",
                   help="watch the walk in PyBullet's window (needs a display, --mode sim)")  # fmt: skip
    r.add_argument("--no-plots", action="store_true", help="skip the figure")

    c = sub.add_parser(
        "compare",
        parents=[common, walk, execs],
        help="many generators on many terrains (default: all of each)",
        description="Run the chosen generators on the chosen terrains with the same plans; "
        "write one tidy table (results.csv, results.parquet), report.md and plots into --out "
        "(default results/compare). Resumes: finished runs in --out are not run again.",
    )
    c.add_argument("-g", "--generators", default=None, metavar="A,B",
                   help="comma-separated generator names (default: every registered one)")  # fmt: skip
    c.add_argument("-t", "--terrains", default=None, metavar="A,B",
                   help="comma-separated terrain names (default: every known one)")  # fmt: skip
    c.add_argument("--shapes", default="linear,switch", metavar="A,B",
                   help="ZMP transfer shapes (default linear,switch: the DSP claim compares them)")  # fmt: skip

    s = sub.add_parser(
        "sweep",
        parents=[common, walk, execs],
        help="a grid of plan and generator parameters",
        description="Every combination of the --grid axes, for the chosen generators and "
        "terrains; rows written as each run finishes (runs.jsonl), so an interrupted sweep "
        "resumes; tables, report and plots into --out (default results/sweep).",
        epilog="Grid axes: plan fields (n_steps, step_length, step_width, step_duration, "
        "dsp_duration, max_jerk, max_com_speed, shape, dt, com_height, initial_rest, final_rest), "
        "sim.physics_dt, sim.swing_height, sim.sensor_noise_n, seed, terrain.NAME, param.NAME "
        "(every generator having it) or param.GENERATOR.NAME. "
        "Example: --grid max_jerk=10,20,40 --grid step_length=0.06,0.1 --grid param.horizon=16,32",
    )
    s.add_argument("--grid", action="append", default=[], metavar="AXIS=V1,V2,...",
                   help="one axis of the grid; repeatable")  # fmt: skip
    s.add_argument("-g", "--generators", default=None, metavar="A,B",
                   help="comma-separated generator names (default: every registered one)")  # fmt: skip
    s.add_argument("-t", "--terrains", default="flat", metavar="A,B",
                   help="comma-separated terrain names (default flat)")  # fmt: skip
    s.add_argument("--shape", default=None, help="ZMP transfer shape (default linear; or a "
                   "grid axis shape=linear,switch)")  # fmt: skip

    for name, cmd in (plugins or {}).items():
        cmd.add_arguments(
            sub.add_parser(name, parents=[common], help=cmd.help, description=cmd.description)
        )
    return ap


# -- helpers --------------------------------------------------------------------------------------
def choose_names(text: str | None, known: Sequence[str], what: str) -> list[str]:
    """The names of a comma-separated option ``--<what>`` (``None``: every known name), each
    checked against ``known`` (a :class:`ValidationError` lists them), duplicates dropped."""
    if text is None:
        return list(known)
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise UsageError(f"--{what}: give at least one name; known: {', '.join(known)}")
    for n in names:
        if n not in known:
            if what == "generators":
                raise UnknownGeneratorError(n, list(known))
            raise ValidationError(f"--{what}", n, f"one of {list(known)}")
    return list(dict.fromkeys(names))


def load_params_file(path: Path) -> dict[str, Any]:
    """A TOML or YAML file as a dict (its top level must be a table / mapping)."""
    if not path.exists():
        raise ValidationError("--params-file", str(path), "an existing file")
    suffix = path.suffix.lower()
    if suffix == ".toml":
        if sys.version_info >= (3, 11):
            import tomllib
        else:  # the same parser, as a package (a dependency on Python 3.10 only)
            import tomli as tomllib

        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise ValidationError("--params-file", str(path), "valid TOML", str(exc)) from None
    elif suffix in (".yaml", ".yml"):
        import yaml

        try:
            data = yaml.safe_load(path.read_text(encoding="utf-8"))
        except yaml.YAMLError as exc:
            raise ValidationError("--params-file", str(path), "valid YAML", str(exc)) from None
        data = {} if data is None else data
    else:
        raise ValidationError("--params-file", str(path), "a .toml, .yaml or .yml file")
    if not isinstance(data, dict):
        raise ValidationError("--params-file", str(path), "a table (mapping) at the top level")
    return data


@dataclasses.dataclass
class _Inputs:
    params: dict[str, Any]
    plan: Any
    sim: Any
    metrics: list[str] | None = None


def _inputs(args: argparse.Namespace, generators: Sequence[str], shape: str | None) -> _Inputs:
    """Generator parameters, plan and sim settings from --params-file, then the options."""
    from analysis.metric_defs import report_metrics, select
    from analysis.runs import PlanSettings, SimSettings, coerce
    from analysis.sweep import parse_assignment, sim_setting_types

    params: dict[str, Any] = {}
    plan_over: dict[str, Any] = {}
    sim_over: dict[str, Any] = {}
    metrics: Any = None
    if args.params_file is not None:
        data = load_params_file(args.params_file)
        from zmpbench.registry import list_generators

        registered = set(list_generators())
        for key, value in data.items():
            if key == "plan" and isinstance(value, dict):
                plan_over.update(value)
            elif key in ("walk", "sim") and isinstance(value, dict):
                sim_over.update(_dotted(value))
            elif key == "report" and isinstance(value, dict):
                metrics = report_metrics(value, f"{args.params_file}: [report]")
            elif key in registered and isinstance(value, dict):
                for name, v in value.items():
                    params[f"{key}.{name}"] = v
            elif isinstance(value, dict):
                raise ValidationError(
                    f"{args.params_file}: [{key}]",
                    key,
                    f"plan, walk, report or a registered generator, one of {sorted(registered)}",
                )
            else:
                params[key] = value
    for item in args.param:
        name, value = parse_assignment(item, "--param")
        params[name] = value
    for name, _ in PLAN_OPTIONS.values():
        value = getattr(args, f"plan_{name}")
        if value is not None:
            plan_over[name] = value
    for name, _ in SIM_OPTIONS.values():
        value = getattr(args, f"sim_{name}")
        if value is not None:
            sim_over[name] = value
    for item in args.walk_set:
        name, value = parse_assignment(item, "--set")
        sim_over[name] = value
    if shape is not None:
        plan_over["shape"] = shape
    plan_types = typing.get_type_hints(PlanSettings)
    sim_types = sim_setting_types()
    for name, value in list(plan_over.items()):
        if name not in plan_types:
            raise ValidationError(f"plan.{name}", value, f"a plan field among {sorted(plan_types)}")
        plan_over[name] = coerce(f"plan.{name}", plan_types[name], value)
    for name, value in list(sim_over.items()):
        if name not in sim_types:
            raise ValidationError(
                "walk setting", name, f"a WalkSettings path among {sorted(SimSettings.paths())}"
            )
        sim_over[name] = coerce(name, sim_types[name], value)
    if args.metrics is not None:
        metrics = select(args.metrics, "--metrics")
    return _Inputs(params, PlanSettings(**plan_over), SimSettings().replace(sim_over), metrics)


#: The parts of WalkSettings a [walk] table may nest.
PARTS = ("timing", "swing", "com_height", "servo", "contact", "feedback", "disturbances", "fall")


def _dotted(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested [walk] table (``[walk.swing] height = 0.03``) as dotted paths."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict) and not prefix and key in PARTS:
            out.update(_dotted(value, f"{path}."))
        else:
            out[path] = value
    return out


def _check_gui(args: argparse.Namespace, mode: str) -> None:
    if not getattr(args, "gui", False):
        return
    if mode != "sim":
        raise UsageError("--gui shows the PyBullet walk: use it with --mode sim")
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise UsageError(
            "--gui needs a display, and none is set (DISPLAY is empty); run without --gui, "
            "or on a machine with a desktop (or under xvfb-run)"
        )


def _say(args: argparse.Namespace, text: str) -> None:
    if not args.quiet:
        print(text)


def _command_line(argv: Sequence[str]) -> str:
    return "zmpbench " + " ".join(shlex.quote(a) for a in argv)


# -- commands -------------------------------------------------------------------------------------
def cmd_generators(args: argparse.Namespace) -> int:
    from analysis.runs import known_terrains, parameter_types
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
    from analysis.runs import RunSpec, check_terrain, execute_with_traces, split_params
    from analysis.sweep import parse_assignment, parse_terrain_value, write_tables, write_traces
    from analysis.tables import atomic_write_text
    from zmpbench.registry import generator_class

    generator_class(args.generator)  # UnknownGeneratorError lists the known ones
    mode = args.mode or "sim"
    _check_gui(args, mode)
    check_terrain(args.terrain)
    inp = _inputs(args, [args.generator], args.shape)
    params = split_params([args.generator], inp.params)[args.generator]
    tparams = dict(parse_assignment(t, "--terrain-param") for t in args.terrain_param)
    spec = RunSpec.make(
        args.generator,
        params,
        terrain=args.terrain,
        terrain_params={k: parse_terrain_value(v) for k, v in tparams.items()},
        plan=inp.plan,
        mode=mode,
        seed=args.seed,
        sim=inp.sim,
        plan_file=args.plan_file,
    )
    from analysis.runs import build_plan

    build_plan(spec)  # a plan the settings cannot make is a usage error, before any work
    out = args.out or Path("results/run")
    row, traces = execute_with_traces(spec, gui=args.gui)
    out.mkdir(parents=True, exist_ok=True)
    record = dict(row)
    if mode == "sim":  # every run records the settings it used and the versions it ran on
        from analysis.runs import walk_settings
        from zmpbench.sim.walk import versions

        record["settings"] = walk_settings(spec).to_dict()
        record["versions"] = versions(spec.sim.engine)
    atomic_write_text(out / "run.json", jsonio.dumps(record, indent=1) + "\n")
    write_tables([row], out)
    figs: list[str] = []
    if traces is not None:
        write_traces(out, row["key"], traces)
        if not args.no_plots:
            from analysis.plots import terrain_overlays

            figs = [p.name for p in terrain_overlays([row], {row["key"]: traces}, out)]
    from analysis.metric_defs import names
    from analysis.report import outcome, write_report

    write_report([row], out / "report.md", title=f"zmpbench run: {args.generator}",
                 command=_command_line(argv), figures=figs, metrics=inp.metrics)  # fmt: skip
    if row["status"] == "error":
        print(f"zmpbench: run failed: {row['error']}", file=sys.stderr)
        return EXIT_FAILURE
    if not args.quiet:
        print(f"{args.generator} on {args.terrain} ({mode}): {outcome(row)}")
        for k in inp.metrics or names(view="cli"):
            if row.get(k) is not None:
                print(f"  {k} = {row[k]:.6g}")
        print(f"written to {out}/ (run.json, results.csv, results.parquet, report.md)")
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
    from analysis.sweep import make_executor, read_traces, run_sweep

    workers = args.workers
    if workers is not None and workers < 1:
        raise ValidationError("--workers", workers, "an integer >= 1")
    executor = make_executor(args.executor, workers, args.scheduler)
    _say(args, f"{len(specs)} runs on {executor.name} ({executor.workers} workers) -> {out}/")
    try:
        outcome = run_sweep(specs, out, executor, progress=not args.quiet and None)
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
    if not args.no_plots:
        from analysis.plots import metric_panels, terrain_overlays
        from analysis.report import varying_columns

        traces = {r["key"]: t for r in rows if (t := read_traces(out, r["key"])) is not None}
        figs = [p.name for p in terrain_overlays(rows, traces, out, varying_columns(rows))]
        panel = metric_panels(rows, out, metrics)
        if panel is not None:
            figs.append(panel.name)
    report = write_report(rows, out / "report.md", title=title, command=_command_line(argv),
                          executor=f"{executor.name}, {executor.workers} workers",
                          figures=figs, metrics=metrics)  # fmt: skip
    _say(args, f"{outcome.executed} runs executed, {outcome.skipped} found done; "
               f"{report}, {out / 'results.csv'}, {out / 'results.parquet'}")  # fmt: skip
    errors = [r for r in rows if r.get("status") == "error"]
    if errors:
        for r in errors:
            print(f"zmpbench: run {r['key']} ({r['generator']}) failed: {r['error']}",
                  file=sys.stderr)  # fmt: skip
        return EXIT_FAILURE
    if not args.quiet:
        from analysis.report import claims
        from analysis.tables import to_markdown

        print(to_markdown(claims(rows), ["claim", "scope", "holds", "evidence"]))
    return EXIT_OK


def cmd_compare(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from analysis.runs import SHAPES, known_terrains
    from analysis.sweep import grid_specs
    from zmpbench.registry import list_generators

    gens = choose_names(args.generators, list_generators(), "generators")
    terrains = choose_names(args.terrains, known_terrains(), "terrains")
    shapes = choose_names(args.shapes, list(SHAPES), "shapes")
    mode = args.mode or "sim"
    inp = _inputs(args, gens, None)
    specs = grid_specs(gens, terrains, {"shape": shapes}, plan=inp.plan, sim=inp.sim,
                       params=inp.params, mode=mode, seed=args.seed)  # fmt: skip
    return _many(args, argv, specs, args.out or Path("results/compare"), "zmpbench comparison",
                 inp.metrics)  # fmt: skip


def cmd_sweep(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from analysis.runs import known_terrains
    from analysis.sweep import grid_specs, parse_grid
    from zmpbench.registry import list_generators

    gens = choose_names(args.generators, list_generators(), "generators")
    terrains = choose_names(args.terrains, known_terrains(), "terrains")
    grid = parse_grid(args.grid)
    if not grid:
        raise UsageError("sweep: give at least one --grid AXIS=V1,V2 (see zmpbench sweep --help)")
    mode = args.mode or "model"
    inp = _inputs(args, gens, args.shape)
    specs = grid_specs(gens, terrains, grid, plan=inp.plan, sim=inp.sim, params=inp.params,
                       mode=mode, seed=args.seed)  # fmt: skip
    return _many(args, argv, specs, args.out or Path("results/sweep"), "zmpbench sweep",
                 inp.metrics)  # fmt: skip


# -- entry point ----------------------------------------------------------------------------------
def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``zmpbench`` command with ``argv`` (default ``sys.argv[1:]``); returns the exit
    code (0 success, 1 failure, 2 usage or parameter error, 130 interrupted)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    plugins = plugin_commands()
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
    }
    commands.update({name: partial(cmd.run, args) for name, cmd in plugins.items()})
    try:
        return commands[args.command]()
    except (ValidationError, UnknownNameError, UsageError) as exc:
        print(f"zmpbench {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("zmpbench: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # e.g. `zmpbench generators | head`: stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_FAILURE
    except ZmpBenchError as exc:
        print(f"zmpbench {args.command}: failed: {exc}", file=sys.stderr)
        return EXIT_FAILURE
