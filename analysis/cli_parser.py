"""The argparse parser of the ``zmpbench`` command: its subcommands (``generators``, ``run``,
``compare``, ``sweep`` and the plug-ins'), their options and help texts. argparse's own usage
errors are one line, exit code 2, like every other bad input."""

from __future__ import annotations

import argparse
import typing
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from analysis.cli_errors import EXIT_USAGE, one_line
from analysis.cli_inputs import PLAN_OPTIONS, SIM_OPTIONS

if TYPE_CHECKING:
    from analysis.cli_plugins import Command


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors on one line (exit code 2), like every other bad input."""

    def error(self, message: str) -> typing.NoReturn:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")


def _text_arg(what: str) -> Callable[[str], str]:
    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f"expected {what}, got an empty value")
        return text

    parse.__name__ = what
    return parse


def _path_arg(what: str) -> Callable[[str], Path]:
    def parse(text: str) -> Path:
        if not text.strip():
            raise argparse.ArgumentTypeError(f"expected {what}, got an empty path")
        return Path(text)

    parse.__name__ = what
    return parse


def _parser(plugins: dict[str, Command] | None = None) -> argparse.ArgumentParser:
    from zmpbench import __version__

    ap = _Parser(
        prog="zmpbench",
        description="Humanoid walking pattern generators side by side (seed paper: "
        "convolution-sum walking patterns for uneven terrain).",
        epilog="Exit codes: 0 success (a fall is a result), 1 failure, 2 usage or parameter "
        "error, 130 interrupted. See docs/cli.md and docs/bad-input.md.",
    )
    ap.add_argument("--version", action="version", version=f"zmpbench {__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", required=True)

    common = _Parser(add_help=False)
    common.add_argument("--out", type=_path_arg("an output folder"), help="output folder")
    common.add_argument("--quiet", action="store_true", help="no progress bar, no summary")

    g = sub.add_parser(
        "generators",
        parents=[common],
        help="list the registered generators, their parameters and defaults",
        description="The generator registry: each generator's parameters (type, default), "
        "and the known terrains.",
    )
    g.add_argument("--json", action="store_true", help="print JSON instead of text")

    walk = _Parser(add_help=False)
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
    pg.add_argument("--params-file", type=_path_arg("a parameter file"), metavar="FILE",
                    help="parameters from TOML or YAML: top-level NAME = VALUE, "
                    "[GENERATOR] tables, [plan], [walk] (walk settings; [sim] is read "
                    "as [walk]) and [report] tables")  # fmt: skip
    pg.add_argument("--metrics", default=None, metavar="A,B",
                    help="metrics of the report's table, the panels and the summary printed "
                    "(registered names, docs/cli.md; default: the registry's)")  # fmt: skip

    execs = _Parser(add_help=False)
    eg = execs.add_argument_group("where the runs execute")
    eg.add_argument("--executor", choices=("serial", "process", "dask"), default="process",
                    help="serial, a local process pool (default) or Dask")  # fmt: skip
    eg.add_argument("--workers", type=int, default=None, metavar="N",
                    help="processes of the local pool, 1 to 256 (default: one per core)")  # fmt: skip
    eg.add_argument("--scheduler", metavar="ADDRESS", type=_text_arg("a scheduler address"),
                    help="a Dask scheduler address, e.g. tcp://10.0.0.1:8786 (implies dask)")  # fmt: skip
    eg.add_argument("--max-runs", type=int, default=None, metavar="N",
                    help="refuse a grid of more than N runs (default 10000, the cap; at most "
                    "1000000)")  # fmt: skip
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
    r.add_argument("--plan-file", type=_path_arg("a plan file"), default=None, metavar="FILE",
                   help="walk the footsteps and timing of a plan file (YAML, JSON or TOML; "
                   "docs/plans.md) instead of the walk options")  # fmt: skip
    r.add_argument("--shape", default=None, help="ZMP transfer: linear (default), switch, "
                   "cosine, quintic")  # fmt: skip
    r.add_argument("--gui", action="store_true",
                   help="watch the walk in PyBullet's window (needs a display, --mode sim)")  # fmt: skip
    r.add_argument("--video", type=_path_arg("a video file"), default=None, metavar="FILE",
                   help="record the walk headless, FILE ending in .mp4 or .gif (1280x720, 30 "
                   "frames per simulated second, side camera, ZMP and support polygon drawn; "
                   "--mode sim); the numbers are the same as without")  # fmt: skip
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
    c.add_argument("--videos", action="store_true",
                   help="also write each simulated run's video to OUT/videos/<key>.mp4 (1280x720, "
                   "30 fps; rendered in the run's own process)")  # fmt: skip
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

    from analysis.ladder_cli import add_arguments as add_ladder

    add_ladder(sub, [common, execs])
    for name, cmd in (plugins or {}).items():
        cmd.add_arguments(
            sub.add_parser(name, parents=[common], help=cmd.help, description=cmd.description)
        )
    return ap
