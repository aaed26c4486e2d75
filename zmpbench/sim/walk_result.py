"""What a simulated walk records: :class:`WalkResult` (one row per physics step, the plan, the
settings and the versions of the engine and libraries it ran with), made by
:func:`zmpbench.sim.walk.simulate_walk`."""

from __future__ import annotations

import functools
import math
import platform
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from typing import Any

import numpy as np

from zmpbench.plan import FootstepPlan
from zmpbench.reference import ZmpReference
from zmpbench.sim.settings import WalkSettings
from zmpbench.trajectory import Trajectory

FEET = ("left", "right")


@dataclass(frozen=True)
class WalkResult:
    """Everything recorded during one simulated walk. Arrays have one row per physics step.

    Attributes:
        times: time after each physics step [s], (n,).
        zmp: sensor ZMP (x, y) in the world [m], (n, 2); NaN without contact.
        com: measured whole-body CoM (x, y, z) [m], (n, 3).
        com_target: the controller's CoM target at the same times [m], (n, 3).
        joint_names: the 25 joint names (columns of the joint arrays).
        joint_angles: [rad], (n, 25).
        joint_torques: applied motor torques [N m], (n, 25).
        contact: per foot (columns ``FEET`` = left, right) whether any of its pads is loaded, (n, 2).
        pad_forces: normal force of each pad [N], (n, 8): left FL FR RL RR, right FL FR RL RR.
        sole_positions: sole-frame origins of the left and right foot [m], (n, 2, 3).
        pad_positions: the eight pads' positions [m], (n, 8, 3), the order of ``pad_forces``
            (the stance foot's tilt and pad hull, :mod:`analysis.walk_metrics`); None in results
            made without it.
        trajectory: the planned CoM at the generator's rate, world frame.
        reference_fine: the plan's ZMP reference sampled at the physics rate (phases, polygons).
        plan: the plan walked (DSPs as used by the reference).
        generator: registered generator name. generator_params: its parameters.
        com_height: the CoM height H the generator used [m].
        generator_dt, physics_dt, ik_dt: periods [s]. swing_height: [m].
        fell: whether the robot fell. time_of_fall: when [s] (None if it did not).
        fall_reason: why the walk ended early (fall or IK), None if it did not.
        completed: the whole plan was walked without fall or IK failure.
        steps_completed: swings whose landing time was reached before the walk ended.
        distance_m: horizontal distance between the feet's midpoint at the start and at the end [m].
        wall_time_s: wall time of the whole call (planning, IK, physics, measurements) [s].
        timings: wall time of each part [s] (``generation``, ``ik``, ``simulation``).
        seed: the seed of the sensor noise.
        settings: every setting of the walk (:class:`~zmpbench.sim.settings.WalkSettings`).
        versions: the engine's, the libraries' and Python's versions, for the record.
        feedback: ``"open_loop"`` or ``"replan"`` and the estimator (``"kinematic"``,
            ``"ground_truth"``); replans: how many generator ticks re-planned from the state.
        ik_clamped_knots: with ``feedback.ik_limits = "clamp"``, how many IK knots had a leg
            target held within the leg's limits (0 otherwise).
        terrain: the terrain walked on (None: the flat plane).
        vertical_zmp_error: per recorded sample, the ZMP shift the planned CoM's vertical motion
            causes (:meth:`WalkingController.vertical_zmp_error`) [m], (n, 2).
    """

    times: np.ndarray
    zmp: np.ndarray
    com: np.ndarray
    com_target: np.ndarray
    joint_names: tuple[str, ...]
    joint_angles: np.ndarray
    joint_torques: np.ndarray
    contact: np.ndarray
    pad_forces: np.ndarray
    sole_positions: np.ndarray
    trajectory: Trajectory
    reference_fine: ZmpReference
    plan: FootstepPlan
    generator: str
    generator_params: Mapping[str, Any]
    com_height: float
    generator_dt: float
    physics_dt: float
    ik_dt: float
    swing_height: float
    fell: bool
    time_of_fall: float | None
    fall_reason: str | None
    completed: bool
    steps_completed: int
    distance_m: float
    wall_time_s: float
    timings: Mapping[str, float] = field(default_factory=dict)
    seed: int = 0
    settings: WalkSettings = field(default_factory=WalkSettings)
    terrain: Any = None
    vertical_zmp_error: np.ndarray | None = None
    versions: Mapping[str, str] = field(default_factory=dict)
    replans: int = 0
    pad_positions: np.ndarray | None = None
    ik_clamped_knots: int = 0

    @property
    def feedback(self) -> str:
        """The feedback mode, with the estimator when it is not open loop."""
        fb = self.settings.feedback
        return fb.mode if fb.mode == "open_loop" else f"{fb.mode} ({fb.estimator})"

    def __len__(self) -> int:
        return int(self.times.size)

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.times[-1]) if self.times.size else 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second (whole call)."""
        return self.duration / self.wall_time_s if self.wall_time_s > 0 else math.inf


def versions(engine: str = "pybullet") -> dict[str, str]:
    """The versions of Python, zmpbench, the engine and the numerical libraries (a new dict)."""
    return dict(_versions(engine))


@functools.cache
def _versions(engine: str) -> dict[str, str]:
    """:func:`versions`, read once per process (the package metadata costs ~0.15 s a walk)."""
    out = {"python": platform.python_version()}
    for dist in ("zmpbench", engine, "numpy", "scipy", "control", "osqp", "qpsolvers"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:
            out[dist] = "not installed"
    return out
