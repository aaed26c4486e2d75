"""The inputs of a ``zmpbench`` command, checked before any work: the walk options
(:data:`PLAN_OPTIONS`, :data:`SIM_OPTIONS`), comma-separated names, the ``--params-file`` tables
(read by :mod:`analysis.cli_files`: its ``[plan]``, ``[walk]``, ``[report]`` and generator
tables), ``--param`` and ``--set`` assignments, ``--gui`` / ``--video``; the output folder's checks
are in :mod:`analysis.cli_files` too. Each bad value is a typed error naming its option
(``docs/bad-input.md``)."""

from __future__ import annotations

import argparse
import dataclasses
import os
import typing
from collections.abc import Sequence
from typing import Any

from analysis.cli_errors import USAGE_ERRORS, UsageError, option
from analysis.cli_files import (  # noqa: F401  (re-exported)
    MAX_PARAMS_FILE_BYTES,
    check_out,
    load_params_file,
    made_out,
)
from zmpbench.errors import UnknownGeneratorError, ValidationError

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
        "LIPM height H [m] (default: the robot's walking CoM height; HOAP-2: 0.2363 m)",
    ),
    "--initial-rest": ("initial_rest", "standing before the walk [s] (default 1)"),
    "--final-rest": ("final_rest", "standing after the walk [s] (default 1)"),
}
SIM_OPTIONS = {
    "--physics-dt": (
        "physics_dt",
        "physics step [s] (default: the engine's, PyBullet 0.0025, MuJoCo 0.001)",
    ),
    "--swing-height": ("swing_height", "swing-foot clearance [m] (default 0.02)"),
    "--sensor-noise": ("sensor_noise_n", "force-sensor noise std [N], seeded (default 0)"),
}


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


@dataclasses.dataclass
class _Inputs:
    params: dict[str, Any]
    plan: Any
    sim: Any
    metrics: list[str] | None = None


def _inputs(args: argparse.Namespace, generators: Sequence[str], shape: str | None) -> _Inputs:
    """Generator parameters, plan and sim settings from --params-file, then the options.

    Records in ``args._sources`` which option (or file) gave each value, by the name its errors
    carry (``plan.n_steps`` -> ``--steps``), so that an error names the option."""
    from analysis.metric_defs import report_metrics, select
    from analysis.run_params import coerce
    from analysis.run_spec import PlanSettings, SimSettings
    from analysis.sweep_grid import parse_assignment, sim_setting_types
    from zmpbench.sim.settings import FLAT_NAMES

    params: dict[str, Any] = {}
    plan_over: dict[str, Any] = {}
    sim_over: dict[str, Any] = {}
    metrics: Any = None
    sources: dict[str, str] = getattr(args, "_sources", {})
    args._sources = sources

    def param_source(name: str, where: str) -> None:
        sources[name] = where
        if "." not in name:
            for g in generators:
                sources[f"{g}.{name}"] = where

    def sim_source(name: str, where: str) -> None:
        sources[name] = where
        if name in FLAT_NAMES:
            sources[FLAT_NAMES[name]] = where

    if args.params_file is not None:
        file_opt = f"--params-file {args.params_file}"
        with option("--params-file"):
            data = load_params_file(args.params_file)
        from zmpbench.registry import list_generators

        registered = set(list_generators())
        with option(file_opt):
            for key, value in data.items():
                if key == "plan" and isinstance(value, dict):
                    plan_over.update(value)
                    for k in value:
                        sources[f"plan.{k}"] = f"{file_opt} [plan]"
                elif key in ("walk", "sim") and isinstance(value, dict):
                    flat = _dotted(value)
                    sim_over.update(flat)
                    for k in flat:
                        sim_source(k, f"{file_opt} [{key}]")
                elif key == "report" and isinstance(value, dict):
                    metrics = report_metrics(value, f"{args.params_file}: [report]")
                elif key in registered and isinstance(value, dict):
                    for name, v in value.items():
                        params[f"{key}.{name}"] = v
                        sources[f"{key}.{name}"] = f"{file_opt} [{key}]"
                elif isinstance(value, dict):
                    raise ValidationError(
                        f"{args.params_file}: [{key}]",
                        key,
                        f"plan, walk, report or a registered generator, one of {sorted(registered)}",
                    )
                else:
                    params[key] = value
                    param_source(key, file_opt)
    for item in args.param:
        with option("--param"):
            name, value = parse_assignment(item, "--param")
        params[name] = value
        param_source(name, "--param")
    for opt, (name, _) in PLAN_OPTIONS.items():
        value = getattr(args, f"plan_{name}")
        if value is not None:
            plan_over[name] = value
            sources[f"plan.{name}"] = opt
            sources.setdefault(name, opt)  # the core's checks name a field without "plan."
    for opt, (name, _) in SIM_OPTIONS.items():
        value = getattr(args, f"sim_{name}")
        if value is not None:
            sim_over[name] = value
            sim_source(name, opt)
    for item in args.walk_set:
        with option("--set"):
            name, value = parse_assignment(item, "--set")
        sim_over[name] = value
        sim_source(name, "--set")
    if shape is not None:
        plan_over["shape"] = shape
        sources["plan.shape"] = "--shape"
    sources.setdefault("seed", "--seed")
    plan_types = typing.get_type_hints(PlanSettings)
    sim_types = sim_setting_types()
    for name, value in list(plan_over.items()):
        with option(sources.get(f"plan.{name}", "--params-file")):
            if not isinstance(name, str) or name not in plan_types:
                raise ValidationError(
                    f"plan.{name}", value, f"a plan field among {sorted(plan_types)}"
                )
            plan_over[name] = coerce(f"plan.{name}", plan_types[name], value)
    for name, value in list(sim_over.items()):
        with option(sources.get(name, "--set")):
            if name not in sim_types:
                raise ValidationError(
                    "walk setting", name, f"a WalkSettings path among {sorted(SimSettings.paths())}"
                )
            sim_over[name] = coerce(name, sim_types[name], value)
    if args.metrics is not None:
        with option("--metrics"):
            metrics = select(args.metrics, "--metrics")
    try:
        plan = PlanSettings(**plan_over)
        sim = SimSettings().replace(sim_over)
    except USAGE_ERRORS as exc:
        where = sources.get(getattr(exc, "name", None) or "")
        if where is not None and getattr(exc, "option", None) is None:
            exc.option = where  # type: ignore[union-attr]
        raise
    return _Inputs(params, plan, sim, metrics)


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


def _check_video(args: argparse.Namespace, mode: str) -> Any:
    """The :class:`~zmpbench.sim.video.VideoSpec` of ``--video``, checked before any work."""
    if getattr(args, "video", None) is None:
        return None
    if mode != "sim":
        raise UsageError("--video records the PyBullet walk: use it with --mode sim")
    from zmpbench.sim.video import VideoSpec

    with option("--video"):
        return VideoSpec(args.video, progress=not args.quiet)


def _walk_options(args: argparse.Namespace) -> str:
    """The options that made the walk, for an error of the walk as a whole (a DSP that the
    jerk bound makes longer than the step, a walk too long for the sample cap)."""
    if getattr(args, "plan_file", None) is not None:
        return f"--plan-file {args.plan_file}"
    given = [o for o, (n, _) in PLAN_OPTIONS.items() if getattr(args, f"plan_{n}") is not None]
    if args.params_file is not None:
        given.append(f"--params-file {args.params_file}")
    return f"the walk ({', '.join(given) or 'default options'})"
