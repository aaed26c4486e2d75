"""What the robustness study runs: its configuration (:class:`StudyConfig`, checked), the two
presets (:data:`PRESETS`), the feedback modes and the tasks it splits into.

A **cell** is one generator x mode x terrain x onset phase x push direction: one search
(:mod:`analysis.robustness.bisection`). A **group** is a cell without its direction: its walks
share one saved state just before the push, so a task bisects every pending direction of one
group. A **random task** is one seed of the random disturbance sets of one generator x mode x
terrain (:mod:`analysis.robustness.random_sets`).

Modes: ``"open_loop"`` (the paper), ``"replan"`` (re-planning from the measured CoM state at each
generator period; only for generators whose ``Capabilities.replans_from_state``) and
``"stabilizer"`` (open loop with the ``com_zmp`` stabilizer, or ``StudyConfig.stabilizer``);
``"replan_clamp"`` (re-planning with ``feedback.ik_limits = "clamp"``: a leg target past the
leg's limits is held within them instead of ending the walk as an IK stop; not in the default
modes).
Terrain ``"standing"`` is the robot standing on flat ground (phase ``"standing"``: a push 1 s
after the start, the plan's first step 5 s later); the others are walks planned across the
named terrain (``flat`` is the paper's walk), pushed at the plan's middle swing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from analysis.robustness.bisection import GALLOP_RATIO, GUESS_FACTOR
from zmpbench.checks import as_float, integer
from zmpbench.errors import ParameterError
from zmpbench.sim.disturbances import PHASES

#: Every mode; a study runs :data:`DEFAULT_MODES` unless told (``replan_clamp`` is asked for).
MODES = ("open_loop", "replan", "stabilizer", "replan_clamp")
DEFAULT_MODES = ("open_loop", "replan", "stabilizer")
#: The modes that re-plan from the measured state (they need ``replans_from_state``).
REPLAN_MODES = ("replan", "replan_clamp")
STANDING = "standing"
#: The 8 directions [deg] from +x (forward) towards +y (left).
DIRECTIONS_8 = (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)
#: The study's survival window after the push ends [s].
WINDOW_S = 3.0


@dataclass(frozen=True)
class RandomSets:
    """Seeded random disturbance sets (``docs/robustness.md``): per seed, ``walks`` walks, each
    with one push of impulse ~ U[``impulse_low``, ``impulse_high``] N s, direction ~ U[0, 360)
    deg, onset phase uniform over the four phases of the plan's middle swing (standing: the one
    standing onset), duration ``duration`` s; the survival rate is the share survived, reported
    per seed and as mean, standard deviation, min and max over ``seeds``."""

    seeds: tuple[int, ...] = (0, 1, 2)
    walks: int = 8
    impulse_low: float = 0.5
    impulse_high: float = 3.0
    terrains: tuple[str, ...] = ("flat",)

    def __post_init__(self) -> None:
        seeds = _names("random.seeds", self.seeds, None, int)
        for s in seeds:
            integer("random.seeds", s, 0, 2**31 - 1, ParameterError)
        object.__setattr__(self, "seeds", seeds)
        integer("random.walks", self.walks, 1, 10000, ParameterError)
        lo = as_float("random.impulse_low", self.impulse_low, ParameterError)
        hi = as_float("random.impulse_high", self.impulse_high, ParameterError)
        if not 0.0 < lo <= hi <= 200.0:
            raise ParameterError("random.impulse", (lo, hi), "0 < low <= high <= 200 N s")


@dataclass(frozen=True)
class StudyConfig:
    """Everything a study runs (checked here; module docstring for the terms).

    Attributes:
        generators: registered generator names. modes: among :data:`MODES` (a mode a generator
            cannot run, a re-planning mode without ``replans_from_state``, is left out for it).
        terrains: ``"standing"`` and/or registered terrain names.
        phases: onset phases among ``PHASES`` (walking terrains only).
        directions: push directions [deg], each in [0, 360), distinct.
        bracket: (low, high) of the search [N s]. rel_tol, abs_tol: its tolerance.
        search: ``"guided"`` (from ``guess_factor`` x the cell's impulsive bound, galloping by
            ``gallop_ratio``) or ``"bisection"`` (plain); :mod:`analysis.robustness.bisection`.
        duration: of each push [s]. engine: the physics engine (PyBullet by default, the faster
            for the full table and the one that keeps the paper's claims, ``docs/robustness.md``).
            stabilizer: the stabilizer of mode ``"stabilizer"``. n_steps: steps of the flat walk.
        random: the random disturbance sets, or None.
        generator_params: ``(generator, ((name, value), ...))`` pairs: parameters a generator
            of the study is built with (default: none, each generator's defaults), e.g.
            ``(("linear_mpc", (("zmp_margin", 0.01),)),)``; checked by building it.
    """

    generators: tuple[str, ...] = ("convolution_sum", "preview_control", "linear_mpc",
                                   "smoothed_reference")  # fmt: skip
    modes: tuple[str, ...] = DEFAULT_MODES
    terrains: tuple[str, ...] = (STANDING, "flat", "stairs_up", "slope_transition")
    phases: tuple[str, ...] = PHASES
    directions: tuple[float, ...] = DIRECTIONS_8
    bracket: tuple[float, float] = (0.1, 6.0)
    rel_tol: float = 0.05
    abs_tol: float = 0.05
    search: str = "guided"
    guess_factor: float = GUESS_FACTOR
    gallop_ratio: float = GALLOP_RATIO
    duration: float = 0.1
    engine: str = "pybullet"
    stabilizer: str = "com_zmp"
    n_steps: int = 6
    random: RandomSets | None = field(default_factory=RandomSets)
    generator_params: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = ()

    def __post_init__(self) -> None:
        from analysis.robustness.bisection import (
            check_bracket,
            check_guess_factor,
            check_ratio,
            search_method,
        )
        from zmpbench.registry import list_generators
        from zmpbench.sim.settings import ENGINES
        from zmpbench.sim.stabilizer import list_stabilizers
        from zmpbench.terrain import list_terrains

        object.__setattr__(self, "generators", _names("generators", self.generators,
                                                      list_generators()))  # fmt: skip
        object.__setattr__(self, "modes", _names("modes", self.modes, MODES))
        object.__setattr__(self, "terrains", _names("terrains", self.terrains,
                                                    [STANDING, *list_terrains()]))  # fmt: skip
        object.__setattr__(self, "phases", _names("phases", self.phases, PHASES))
        dirs = _names("directions", self.directions, None, float)
        for d in dirs:
            if not 0.0 <= d < 360.0:
                raise ParameterError("directions", self.directions, "angles in [0, 360) deg")
        object.__setattr__(self, "directions", tuple(float(d) for d in dirs))
        b = self.bracket
        if isinstance(b, (str, bytes)) or not isinstance(b, Sequence) or len(b) != 2:
            raise ParameterError("bracket", b, "(low, high) in N s")
        object.__setattr__(self, "bracket", check_bracket(*b))
        for name in ("rel_tol", "abs_tol", "duration"):
            as_float(name, getattr(self, name), ParameterError)
        if not 0.0 <= self.rel_tol < 1.0:
            raise ParameterError("rel_tol", self.rel_tol, "in [0, 1)")
        if not 0.0 < self.abs_tol <= self.bracket[1] - self.bracket[0]:
            raise ParameterError("abs_tol", self.abs_tol, "in (0, high - low] N s")
        search_method(self.search)
        object.__setattr__(self, "guess_factor", check_guess_factor(self.guess_factor))
        object.__setattr__(self, "gallop_ratio", check_ratio(self.gallop_ratio))
        if not 0.0 < self.duration <= 0.5:
            raise ParameterError("duration", self.duration, "in (0, 0.5] s")
        if self.engine not in ENGINES:
            raise ParameterError("engine", self.engine, f"one of {list(ENGINES)}")
        if self.stabilizer not in list_stabilizers() or self.stabilizer == "identity":
            raise ParameterError("stabilizer", self.stabilizer,
                                 f"one of {[s for s in list_stabilizers() if s != 'identity']}")  # fmt: skip
        integer("n_steps", self.n_steps, 2, 30, ParameterError)
        object.__setattr__(self, "generator_params", _generator_params(self))
        if self.random is not None and not isinstance(self.random, RandomSets):
            raise ParameterError("random", self.random, "a RandomSets or None")

    def params_of(self, generator: str) -> dict[str, Any]:
        """The parameters ``generator`` is built with in this study (module docstring)."""
        return dict(dict(self.generator_params).get(generator, ()))

    def modes_of(self, generator: str) -> list[str]:
        """The modes ``generator`` runs (the re-planning modes need ``replans_from_state``)."""
        from zmpbench.registry import get_generator

        caps = get_generator(generator).capabilities
        return [m for m in self.modes if m not in REPLAN_MODES or caps.replans_from_state]

    def terrains_of(self, generator: str) -> list[str]:
        """The terrains of the study ``generator`` walks: a generator that chooses its footsteps
        on flat ground only (``Capabilities.flat_ground_only``, e.g. ``herdt_mpc``) gets
        standing and flat, and no cell on the others."""
        from zmpbench.registry import get_generator

        if not get_generator(generator).capabilities.flat_ground_only:
            return list(self.terrains)
        return [t for t in self.terrains if t in (STANDING, "flat")]

    def groups(self) -> list[dict[str, Any]]:
        """Every group (generator, mode, terrain, phase) in a fixed order."""
        out = []
        for g in self.generators:
            for m in self.modes_of(g):
                for t in self.terrains_of(g):
                    for ph in (STANDING,) if t == STANDING else self.phases:
                        out.append({"generator": g, "mode": m, "terrain": t, "phase": ph})
        return out

    def cells(self) -> list[dict[str, Any]]:
        return [dict(gr, direction_deg=d) for gr in self.groups() for d in self.directions]

    def random_tasks(self) -> list[dict[str, Any]]:
        if self.random is None:
            return []
        return [{"generator": g, "mode": m, "terrain": t, "seed": s}
                for g in self.generators for m in self.modes_of(g)
                for t in self.random.terrains if t in self.terrains_of(g) or t == "flat"
                for s in self.random.seeds]  # fmt: skip


def cell_key(cell: dict[str, Any]) -> str:
    """The journal key of a cell (bisection) or of a random task."""
    if "seed" in cell:
        return f"random/{cell['generator']}/{cell['mode']}/{cell['terrain']}/seed{cell['seed']}"
    return (f"bisect/{cell['generator']}/{cell['mode']}/{cell['terrain']}/{cell['phase']}/"
            f"{cell['direction_deg']:g}")  # fmt: skip


def _names(name: str, values: Any, accepted: Sequence[Any] | None, kind: type = str) -> tuple:
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or not values:
        raise ParameterError(name, values, "a non-empty sequence")
    out = []
    for v in values:
        if kind is float:
            v = as_float(name, v, ParameterError)
            if not math.isfinite(v):
                raise ParameterError(name, values, "finite numbers")
        elif kind is int:
            if isinstance(v, bool) or not isinstance(v, int):
                raise ParameterError(name, values, "integers")
        elif not isinstance(v, str) or (accepted is not None and v not in accepted):
            raise ParameterError(name, v, f"one of {list(accepted or [])}")
        out.append(v)
    if len(set(out)) != len(out):
        raise ParameterError(name, values, "distinct values")
    return tuple(out)


def _generator_params(config: StudyConfig) -> tuple[tuple[str, tuple[tuple[str, Any], ...]], ...]:
    """:attr:`StudyConfig.generator_params`, checked: each a generator of the study, once,
    with parameters it takes (text values typed as the command line types them; a bad one is
    the generator's typed error), in name order."""
    from analysis.run_params import check_generator_params, coerce_params

    items = config.generator_params
    if isinstance(items, (str, bytes)) or not isinstance(items, Sequence):
        raise ParameterError("generator_params", items, "(generator, ((name, value), ...)) pairs")
    out, seen = [], set()
    for item in items:
        if (isinstance(item, (str, bytes)) or not isinstance(item, Sequence) or len(item) != 2
                or item[0] not in config.generators or item[0] in seen):  # fmt: skip
            raise ParameterError(
                "generator_params", item,
                f"(generator, ((name, value), ...)), each of {list(config.generators)} once",
            )  # fmt: skip
        name, params = item
        try:
            given = {str(k): v for k, v in dict(params).items()}
        except (TypeError, ValueError):
            raise ParameterError("generator_params", item, "(name, value) pairs") from None
        typed = coerce_params(name, given)
        check_generator_params(name, typed)
        pairs = tuple(sorted(typed.items()))
        seen.add(name)
        out.append((name, pairs))
    return tuple(out)


#: ``ci``: a few cells, cheap enough for a test (PyBullet, standing, 2 directions, no random
#: sets); ``full``: the issue's table (4 generators, their modes, standing and 3 terrains,
#: 4 phases, 8 directions) and 3 seeds x 8 random walks on flat ground.
PRESETS: dict[str, StudyConfig] = {
    "ci": StudyConfig(
        generators=("convolution_sum",),
        modes=("open_loop",),
        terrains=(STANDING,),
        directions=(0.0, 90.0),
        bracket=(0.2, 5.0),
        abs_tol=0.2,
        random=None,
    ),  # fmt: skip
    "full": StudyConfig(),
}


def preset(name: str, **changes: Any) -> StudyConfig:
    """A preset by name, with fields changed (checked again)."""
    if name not in PRESETS:
        raise ParameterError("preset", name, f"one of {list(PRESETS)}")
    return replace(PRESETS[name], **changes) if changes else PRESETS[name]
