"""The grids of a sweep: parsing ``--grid AXIS=V1,V2`` and ``NAME=VALUE`` assignments, the types
of the axes (plan fields, walk settings, terrain and generator parameters), and
:func:`grid_specs`, which turns a grid into the list of :class:`~analysis.runs.RunSpec` (capped at
``max_runs``, :data:`MAX_RUNS` by default)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import fields, replace
from typing import Any

import numpy as np

from analysis.run_params import check_terrain, coerce, parameter_types, split_params
from analysis.run_spec import PlanSettings, RunSpec, SimSettings
from analysis.runs import build_plan
from zmpbench.errors import ParameterError

#: Most runs of one grid by default (``--max-runs`` raises it, up to :data:`MAX_RUNS_LIMIT`).
MAX_RUNS = 10_000
#: The largest ``max_runs`` accepted (a million specs already take about a gigabyte).
MAX_RUNS_LIMIT = 1_000_000


PLAN_FIELDS = {f.name: f.type for f in fields(PlanSettings)}


def _plan_types() -> dict[str, Any]:
    import typing

    return typing.get_type_hints(PlanSettings)


def sim_setting_types() -> dict[str, Any]:
    """Every walk setting by dotted path, and the flat names of earlier versions, with its type."""
    from zmpbench.sim.settings import FLAT_NAMES

    types = SimSettings.types()
    return {**types, **{flat: types[path] for flat, path in FLAT_NAMES.items()}}


def grid_keys_help() -> str:
    """One line naming what a grid axis may be."""
    return (
        f"plan fields {sorted(PLAN_FIELDS)}; sim.<any walk setting by dotted path, e.g. sim.swing.height, sim.feedback.mode>; "
        "seed; param.NAME or param.GENERATOR.NAME; terrain.NAME"
    )


def parse_assignment(text: str, option: str) -> tuple[str, str]:
    """``"NAME=VALUE"`` -> (NAME, VALUE); :class:`ParameterError` naming ``option`` otherwise."""
    name, eq, value = text.partition("=")
    if not eq or not name.strip():
        raise ParameterError(option, text, "NAME=VALUE")
    return name.strip(), value.strip()


def parse_generator_params(text: str, option: str) -> tuple[str, dict[str, str]]:
    """``"GEN:NAME=VALUE[;NAME=VALUE]"`` -> (GEN, {NAME: VALUE}) (``--variant``, ``--param``);
    :class:`ParameterError` naming ``option`` otherwise."""
    gen, colon, rest = text.partition(":")
    if not colon or not gen.strip() or not rest.strip():
        raise ParameterError(option, text, "GENERATOR:NAME=VALUE[;NAME=VALUE]")
    return gen.strip(), dict(parse_assignment(a, option) for a in rest.split(";") if a.strip())


def parse_grid(items: Iterable[str]) -> dict[str, list[str]]:
    """``["max_jerk=10,20", "param.horizon=16,32"]`` -> ``{"max_jerk": ["10", "20"], ...}``."""
    grid: dict[str, list[str]] = {}
    for item in items:
        name, values = parse_assignment(item, "--grid")
        vals = [v.strip() for v in values.split(",") if v.strip()]
        if not vals:
            raise ParameterError(f"--grid {name}", values, "one or more comma-separated values")
        if name in grid:
            raise ParameterError("--grid", name, "each axis once")
        grid[name] = vals
    return grid


def grid_specs(
    generators: Sequence[str],
    terrains: Sequence[str] = ("flat",),
    grid: Mapping[str, Sequence[Any]] | None = None,
    *,
    plan: PlanSettings | None = None,
    sim: SimSettings | None = None,
    params: Mapping[str, Any] | None = None,
    mode: str = "model",
    seed: int = 0,
    validate: bool = True,
    max_runs: int = MAX_RUNS,
) -> list[RunSpec]:
    """Every run of a grid, in a deterministic order (generator, terrain, then the grid axes).

    Args:
        generators: registered names. terrains: names from :func:`analysis.runs.known_terrains`.
        grid: axis -> values (text or typed). An axis is a :class:`PlanSettings` field
            (``max_jerk``, ``step_length``, ``step_duration``, ``dsp_duration``, ``dt``,
            ``shape`` ...), ``sim.<field>``, ``seed``, ``terrain.<name>``, ``param.<name>`` (every
            generator with that parameter; the others run once per remaining point) or
            ``param.<generator>.<name>``.
        plan, sim: the base settings the axes vary. params: fixed generator parameters
            (names as in :func:`analysis.runs.split_params`). mode, seed: of every run.
        validate: build each distinct plan now, so that a grid value the plan rejects (a jerk bound
            with no DSP, Eq. 9) is a :class:`ParameterError` here and not a failed run later.
        max_runs: the most runs the grid may hold (default :data:`MAX_RUNS`, at most
            :data:`MAX_RUNS_LIMIT`): a larger grid is a :class:`ParameterError` naming its size,
            raised before any spec is built.

    Raises:
        ParameterError: an unknown axis, generator parameter or terrain; a bad value (naming it
            and its accepted range).
    """
    max_runs = check_max_runs(max_runs)
    plan = plan or PlanSettings()
    sim = sim or SimSettings()
    grid = {k: list(v) for k, v in (grid or {}).items()}
    for terrain in terrains:
        check_terrain(terrain)
    fixed = split_params(generators, params or {})
    plan_types, sim_types = _plan_types(), sim_setting_types()
    common: list[tuple[str, list[Any]]] = []
    param_axes: list[tuple[str, str | None, list[str]]] = []
    for axis, values in grid.items():
        if axis.startswith("param."):
            rest = axis[len("param.") :]
            gen, dot, name = rest.partition(".")
            if dot:
                if gen not in generators:
                    raise ParameterError(
                        f"--grid {axis}", gen, f"a generator being run, one of {list(generators)}"
                    )
                if name not in parameter_types(gen):
                    raise ParameterError(
                        f"--grid {axis}",
                        name,
                        f"a parameter of {gen}: {sorted(parameter_types(gen))}",
                    )
                param_axes.append((name, gen, values))
            else:
                if not any(rest in parameter_types(g) for g in generators):
                    known = sorted({n for g in generators for n in parameter_types(g)})
                    raise ParameterError(
                        f"--grid {axis}", rest, f"a parameter of {list(generators)}: one of {known}"
                    )
                param_axes.append((rest, None, values))
        elif axis == "seed":
            common.append((axis, [coerce("seed", int, v) for v in values]))
        elif axis.startswith("sim."):
            name = axis[4:]
            if name not in sim_types:
                raise ParameterError("--grid", axis, grid_keys_help())
            common.append((axis, [coerce(axis, sim_types[name], v) for v in values]))
        elif axis.startswith("terrain."):
            common.append((axis, [parse_terrain_value(v, f"--grid {axis}") for v in values]))
        elif axis in plan_types:
            common.append((axis, [coerce(f"plan.{axis}", plan_types[axis], v) for v in values]))
        else:
            raise ParameterError("--grid", axis, grid_keys_help())

    size = grid_size(generators, terrains, common, param_axes)
    if size > max_runs:
        axes = [(a, v) for a, v in common] + [(f"param.{n}", v) for n, _, v in param_axes]
        shape = " x ".join(f"{len(v)} {a}" for a, v in axes)
        raise ParameterError(
            "grid size",
            size,
            f"at most {max_runs:,} runs (the cap; --max-runs N or max_runs=N raises it, up to "
            f"{MAX_RUNS_LIMIT:,})",
            f"{len(generators)} generators x {len(terrains)} terrains x {shape or 'no axis'}",
        )

    specs: list[RunSpec] = []
    seen_plans: set[tuple[PlanSettings, str]] = set()
    for gen in generators:
        own = [
            (name, values)
            for name, g, values in param_axes
            if (g == gen) or (g is None and name in parameter_types(gen))
        ]
        names = [a for a, _ in common] + [f"param.{n}" for n, _ in own]
        value_lists = [v for _, v in common] + [v for _, v in own]
        for terrain in terrains:
            for point in itertools.product(*value_lists):
                p_over: dict[str, Any] = {}
                s_over: dict[str, Any] = {}
                t_params: dict[str, Any] = {}
                g_params = dict(fixed[gen])
                run_seed = seed
                for axis, value in zip(names, point, strict=True):
                    if axis == "seed":
                        run_seed = value
                    elif axis.startswith("sim."):
                        s_over[axis[4:]] = value
                    elif axis.startswith("terrain."):
                        t_params[axis[len("terrain.") :]] = value
                    elif axis.startswith("param."):
                        g_params[axis[len("param.") :]] = value
                    else:
                        p_over[axis] = value
                run_plan = replace(plan, **p_over) if p_over else plan
                spec = RunSpec.make(
                    gen,
                    g_params,
                    terrain=terrain,
                    terrain_params=t_params,
                    plan=run_plan,
                    mode=mode,
                    seed=run_seed,
                    sim=sim.replace(s_over) if s_over else sim,
                )
                if validate and (run_plan, terrain) not in seen_plans:
                    seen_plans.add((run_plan, terrain))
                    build_plan(spec)
                specs.append(spec)
    keys = [s.key for s in specs]
    if len(set(keys)) != len(keys):
        specs = list({s.key: s for s in specs}.values())
    return specs


def grid_size(
    generators: Sequence[str],
    terrains: Sequence[str],
    common: Sequence[tuple[str, Sequence[Any]]],
    param_axes: Sequence[tuple[str, str | None, Sequence[Any]]],
) -> int:
    """How many runs :func:`grid_specs` builds (before duplicates are dropped): per generator,
    the terrains times the common axes times the parameter axes that generator has."""
    base = len(terrains) * math.prod(len(v) for _, v in common)
    total = 0
    for gen in generators:
        own = [
            len(values)
            for name, g, values in param_axes
            if (g == gen) or (g is None and name in parameter_types(gen))
        ]
        total += base * math.prod(own)
    return total


def check_max_runs(value: Any, name: str = "max_runs") -> int:
    """``value`` as a grid-size cap: an integer in [1, :data:`MAX_RUNS_LIMIT`]."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(name, value, f"an integer in [1, {MAX_RUNS_LIMIT}]")
    if not 1 <= value <= MAX_RUNS_LIMIT:
        raise ParameterError(name, value, f"an integer in [1, {MAX_RUNS_LIMIT}]")
    return int(value)


def parse_terrain_value(text: Any, name: str = "terrain") -> Any:
    """A terrain parameter from text (``--terrain-param``, a ``terrain.NAME`` grid axis): int,
    float, bool or the text itself; a value that is not text is returned as it is. A number
    that is not finite (``nan``, ``inf``, ``1e400``) is a :class:`ParameterError` naming ``name``."""
    if not isinstance(text, str):
        return text
    for tp in (int, float, bool):
        try:
            value = coerce(name, tp, text)
        except ParameterError:
            continue
        if tp is float and not math.isfinite(value):
            raise ParameterError(name, text, "a finite number")
        return value
    return text
