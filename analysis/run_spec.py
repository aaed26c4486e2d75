"""What a run is: the walk (:class:`PlanSettings`, with the caps of a run, docs/bad-input.md),
the simulation settings (:data:`SimSettings`, the core's ``WalkSettings``) and
:class:`RunSpec`, the plain frozen description of one run with its stable :attr:`RunSpec.key`.
:mod:`analysis.runs` executes one into a row."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from analysis.run_params import check_generator_params, check_terrain, coerce_params
from zmpbench.checks import MAX_SWINGS, as_float, integer, non_negative
from zmpbench.errors import (
    ParameterError,
)
from zmpbench.reference import PEAK_FACTORS
from zmpbench.sim.settings import MAX_PHYSICS_STEPS as SIM_MAX_PHYSICS_STEPS
from zmpbench.sim.settings import MAX_SIMULATED_TIME_S as SIM_MAX_TIME_S
from zmpbench.sim.settings import WalkSettings

MODES = ("model", "sim")
SHAPES = tuple(PEAK_FACTORS)
#: Version of the key's canonical form; bump it when the meaning of a spec field changes.
KEY_VERSION = 1

# -- caps of a run (docs/bad-input.md) --------------------------------------------------------------
# Each bounds the work or the memory of one run; the benchmark's 1,000-step walks and the
# robustness study fit well inside them. A value outside is a ParameterError naming the cap.
#: Most forward steps of a walk (``PlanSettings.n_steps``); with the closing step, the core's
#: 10,000 swings (``zmpbench.checks.MAX_SWINGS``).
MAX_STEPS = MAX_SWINGS - 1
#: Largest |step length| and step width [m].
MAX_STEP_LENGTH_M = 1.0
#: Longest step (DSP + SSP) [s].
MAX_STEP_DURATION_S = 60.0
#: Longest standing before or after the walk [s].
MAX_REST_S = 3600.0
#: Largest CoM jerk bound [m/s^3] and CoM speed [m/s] of Eq. 9.
MAX_JERK_M_S3 = 1e6
MAX_COM_SPEED_M_S = 10.0
#: Longest generator period [s] (the walk settings' ``timing.generator_dt`` has the same).
MAX_DT_S = 1.0
#: LIPM heights accepted [m].
COM_HEIGHT_RANGE_M = (0.01, 10.0)
#: Fewest and most generator samples of one walk (its duration / dt + 1); four make a jerk.
MIN_SAMPLES = 4
MAX_SAMPLES = 2_000_000
#: Longest simulated time of one walk [s] (settle time included) and most physics steps in it:
#: the walk settings' caps (``zmpbench.sim.settings``).
MAX_SIMULATED_TIME_S = SIM_MAX_TIME_S
MAX_PHYSICS_STEPS = SIM_MAX_PHYSICS_STEPS
#: Largest seed (the walk settings' ``disturbances.seed`` and the tables' int64 hold it).
MAX_SEED = 2**63 - 1


# -- settings -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlanSettings:
    """The walk of a run (defaults: the seed paper's simulated walk, Sec. IV).

    Attributes:
        n_steps: forward steps; a closing step follows (``straight_walk``), integer >= 1.
        step_length: [m] (paper 0.1). step_width: lateral foot spacing [m], > 0 (hip spacing).
        step_duration: DSP + SSP [s], > 0 (paper 1.5).
        dsp_duration: fixed double-support duration [s] in [0, step_duration); None: the shortest
            DSP that keeps the CoM jerk within ``max_jerk`` (Eqs. 9-12).
        max_jerk: jerk bound [m/s^3], > 0 (paper 20). max_com_speed: CoM speed in Eq. 9 [m/s].
        shape: ZMP transfer in double support, one of :data:`SHAPES` (``"switch"`` is the instant
            switch of Fig. 4(b)).
        dt: generator sampling period [s], > 0 (paper 0.05).
        com_height: LIPM height H [m]; None: the HOAP-2's walking CoM height
            (:func:`zmpbench.sim.com_height.walking_com_height`, 0.2363 m), in both modes.
        initial_rest, final_rest: standing before and after the walk [s], >= 0.
    """

    n_steps: int = 10
    step_length: float = 0.1
    step_width: float = 0.078
    step_duration: float = 1.5
    dsp_duration: float | None = None
    max_jerk: float = 20.0
    max_com_speed: float = 0.2
    shape: str = "linear"
    dt: float = 0.05
    com_height: float | None = None
    initial_rest: float = 1.0
    final_rest: float = 1.0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if isinstance(self.n_steps, bool) or not isinstance(self.n_steps, (int, np.integer)):
            raise ParameterError("plan.n_steps", self.n_steps, "an integer")
        if not 1 <= self.n_steps <= MAX_STEPS:
            raise ParameterError(
                "plan.n_steps", self.n_steps, f"an integer in [1, {MAX_STEPS}] (cap MAX_STEPS)"
            )
        set_(self, "n_steps", int(self.n_steps))
        m = MAX_STEP_LENGTH_M
        set_(self, "step_length", _ranged("plan.step_length", self.step_length, -m, m, "m"))
        for name, high, unit in (
            ("step_width", MAX_STEP_LENGTH_M, "m"),
            ("step_duration", MAX_STEP_DURATION_S, "s"),
            ("max_jerk", MAX_JERK_M_S3, "m/s^3"),
            ("dt", MAX_DT_S, "s"),
        ):
            set_(self, name, _ranged(f"plan.{name}", getattr(self, name), 0.0, high, unit, True))
        for name, high, unit in (
            ("max_com_speed", MAX_COM_SPEED_M_S, "m/s"),
            ("initial_rest", MAX_REST_S, "s"),
            ("final_rest", MAX_REST_S, "s"),
        ):
            set_(self, name, _ranged(f"plan.{name}", getattr(self, name), 0.0, high, unit))
        if self.dsp_duration is not None:
            d = non_negative("plan.dsp_duration", self.dsp_duration, ParameterError)
            if d >= self.step_duration:
                raise ParameterError(
                    "plan.dsp_duration", d, f"a duration in [0, {self.step_duration:g}) s"
                )
            set_(self, "dsp_duration", d)
        if self.com_height is not None:
            lo, hi = COM_HEIGHT_RANGE_M
            set_(self, "com_height", _ranged("plan.com_height", self.com_height, lo, hi, "m"))
        if not isinstance(self.shape, str) or self.shape not in SHAPES:
            raise ParameterError("plan.shape", self.shape, f"one of {list(SHAPES)}")

    def height(self, robot: str = "hoap2") -> float:
        """The CoM height H used [m]: ``com_height``, or the walking CoM height of ``robot``."""
        if self.com_height is not None:
            return self.com_height
        return robot_com_height(robot)

    def walk_kwargs(self) -> dict[str, Any]:
        """Keywords of :meth:`FootstepPlan.straight_walk` (and of a terrain's planner)."""
        return {
            "n_steps": self.n_steps,
            "step_length": self.step_length,
            "step_width": self.step_width,
            "step_duration": self.step_duration,
            "dsp_duration": 0.0 if self.dsp_duration is None else self.dsp_duration,
            "initial_rest": self.initial_rest,
            "final_rest": self.final_rest,
        }


def _ranged(
    name: str, value: Any, low: float, high: float, unit: str, low_open: bool = False
) -> float:
    """``value`` as a finite float in ``[low, high]`` (``(low, high]``), or a ParameterError
    naming the interval and its unit."""
    v = as_float(name, value, ParameterError)
    if not ((v > low if low_open else v >= low) and v <= high):
        raise ParameterError(
            name, value, f"a number in {'(' if low_open else '['}{low:g}, {high:g}] {unit}"
        )
    return v


#: Settings of a sim-mode run: the walk's :class:`~zmpbench.sim.settings.WalkSettings` (any
#: setting, by dotted path: ``sim.swing.height``, ``sim.feedback.mode``; the flat names
#: ``sim.physics_dt``, ``sim.swing_height``, ``sim.sensor_noise_n`` of earlier versions still work).
SimSettings = WalkSettings


@cache
def robot_com_height(robot: str = "hoap2") -> float:
    """A registered robot's walking CoM height [m] (HOAP-2: 0.2363 m)."""
    from zmpbench.robots import get_robot

    return get_robot(robot).walking_com_height()[0]


def _items(mapping: Mapping[str, Any] | Iterable[tuple[str, Any]] | None) -> tuple:
    if mapping is None:
        return ()
    pairs = mapping.items() if isinstance(mapping, Mapping) else mapping
    return tuple(sorted((str(k), v) for k, v in pairs))


@dataclass(frozen=True)
class RunSpec:
    """Everything one run depends on; picklable, hashable, with a stable :attr:`key`.

    Attributes:
        generator: a registered generator name.
        params: the generator's parameters, as sorted (name, value) pairs (build with
            :meth:`make`, which takes a mapping).
        terrain: a name from :func:`known_terrains`. terrain_params: sorted (name, value) pairs.
        plan: the walk. mode: ``"model"`` or ``"sim"``. seed: the run's seed (sensor noise).
        plan_file: a plan read from a file (:func:`zmpbench.plan_file.load_plan`), as the JSON
            text of :func:`~zmpbench.plan_file.plan_to_dict` (so a spec stays picklable and its
            key changes with the plan), or None: the plan from ``plan`` and the terrain.
        sim: the walk's settings (:class:`~zmpbench.sim.settings.WalkSettings`; used in sim mode
            only; its key and identity record only the settings that differ from the defaults).
    """

    generator: str
    params: tuple[tuple[str, Any], ...] = ()
    terrain: str = "flat"
    terrain_params: tuple[tuple[str, Any], ...] = ()
    plan: PlanSettings = field(default_factory=PlanSettings)
    mode: str = "model"
    seed: int = 0
    sim: SimSettings = field(default_factory=SimSettings)
    plan_file: str | None = None

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ParameterError("mode", self.mode, f"one of {list(MODES)}")
        object.__setattr__(self, "params", _items(self.params))
        object.__setattr__(self, "terrain_params", _items(self.terrain_params))
        object.__setattr__(self, "seed", integer("seed", self.seed, 0, MAX_SEED, ParameterError))

    @classmethod
    def make(
        cls,
        generator: str,
        params: Mapping[str, Any] | None = None,
        terrain: str = "flat",
        terrain_params: Mapping[str, Any] | None = None,
        plan: PlanSettings | None = None,
        mode: str = "model",
        seed: int = 0,
        sim: SimSettings | None = None,
        plan_file: str | Path | None = None,
    ) -> RunSpec:
        """A spec with its generator, parameters and terrain checked now (not in a worker)."""
        typed = coerce_params(generator, params or {})
        check_generator_params(generator, typed)
        check_terrain(terrain)
        return cls(
            generator=generator,
            params=_items(typed),
            terrain=terrain,
            terrain_params=_items(terrain_params),
            plan=plan or PlanSettings(),
            mode=mode,
            seed=seed,
            sim=sim or SimSettings(),
            plan_file=None if plan_file is None else plan_file_text(plan_file),
        )

    def canonical(self) -> dict[str, Any]:
        """The spec as plain JSON data (sorted keys); what :attr:`key` hashes."""
        out: dict[str, Any] = {
            "key_version": KEY_VERSION,
            "generator": self.generator,
            "params": {k: v for k, v in self.params},
            "terrain": self.terrain,
            "terrain_params": {k: v for k, v in self.terrain_params},
            "plan": dataclasses.asdict(self.plan),
            "mode": self.mode,
            "seed": self.seed,
        }
        if self.mode == "sim":
            out["sim"] = {k: _plain(v) for k, v in self.sim.changes().items()}
        if self.plan_file is not None:
            out["plan_file"] = json.loads(self.plan_file)
        return out

    @property
    def key(self) -> str:
        """16 hex digits of the SHA-256 of :meth:`canonical` (stable across runs and machines)."""
        text = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]

    def identity(self) -> dict[str, Any]:
        """The identity columns of this spec's row."""
        out: dict[str, Any] = {
            "key": self.key,
            "generator": self.generator,
            "terrain": self.terrain,
            "mode": self.mode,
            "seed": self.seed,
            "shape": self.plan.shape,
        }
        for k, v in dataclasses.asdict(self.plan).items():
            if k != "shape":
                out[f"plan.{k}"] = v
        if self.mode == "sim":
            for k, v in self.sim.changes().items():
                out[f"sim.{k}"] = _plain(v)
        for k, v in self.terrain_params:
            out[f"terrain.{k}"] = v
        return out


def _plain(value: Any) -> Any:
    """A setting's value as JSON data (tuples as lists, dataclasses as mappings)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _plain(dataclasses.asdict(value))
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def plan_file_text(path: str | Path) -> str:
    """A plan file (YAML, JSON or TOML), validated, as the JSON text a :class:`RunSpec` keeps."""
    from zmpbench.plan_file import load_plan, plan_to_dict

    return json.dumps(plan_to_dict(load_plan(path)), sort_keys=True)
