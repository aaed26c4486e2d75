"""The walking controller's argument checks: a typed one-line error naming the value and what is
accepted (:class:`~zmpbench.errors.ParameterError`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from zmpbench.checks import as_float
from zmpbench.errors import ParameterError
from zmpbench.plan import FootstepPlan
from zmpbench.sim.settings import MAX_PHYSICS_STEPS, MAX_SIMULATED_TIME_S, WalkSettings


def check_walk_size(plan: FootstepPlan, settings: WalkSettings) -> None:
    """:class:`ParameterError` if simulating ``plan`` would pass the caps: more than
    :data:`~zmpbench.sim.settings.MAX_SIMULATED_TIME_S` of walk or more than
    :data:`~zmpbench.sim.settings.MAX_PHYSICS_STEPS` physics steps (what a walk records)."""
    duration, dt = plan.duration, settings.timing.physics_dt
    if duration > MAX_SIMULATED_TIME_S:
        raise ParameterError(
            "plan.duration", duration,
            f"a plan of at most {MAX_SIMULATED_TIME_S:g} s to simulate (MAX_SIMULATED_TIME_S)",
            f"{plan.n_swings} swings",
        )  # fmt: skip
    if duration / dt > MAX_PHYSICS_STEPS:
        raise ParameterError(
            "plan.duration", duration,
            f"at most {MAX_PHYSICS_STEPS:,} physics steps (MAX_PHYSICS_STEPS), i.e. a plan of "
            f"<= {MAX_PHYSICS_STEPS * dt:g} s at timing.physics_dt = {dt:g} s",
        )  # fmt: skip


def check_robot(robot: Any) -> Any:
    """``robot`` if it is a :class:`~zmpbench.robots.Robot`, else :class:`ParameterError`."""
    from zmpbench.robots import Robot

    if not isinstance(robot, Robot):
        hint = " (a name goes in settings.robot)" if isinstance(robot, str) else ""
        raise ParameterError("robot", robot, f"a zmpbench.robots.Robot instance or None{hint}")
    return robot


def check_generator_params(params: Any) -> dict[str, Any]:
    """``params`` (a mapping of parameter names, or None) as a dict, else :class:`ParameterError`."""
    if params is None:
        return {}
    if not isinstance(params, Mapping) or not all(isinstance(k, str) for k in params):
        raise ParameterError(
            "generator_params", params, "a mapping of parameter names (str) to values, or None"
        )
    return dict(params)


def check_pose(pose: Any, robot: Any) -> dict[str, float] | None:
    """A standing pose: None, or a mapping of the robot's joint names to finite angles [rad]."""
    if pose is None:
        return None
    names = tuple(robot.joint_names)
    if not isinstance(pose, Mapping):
        raise ParameterError("initial_pose", pose, "a mapping of joint names to angles [rad]")
    out = {}
    for key, value in pose.items():
        if not isinstance(key, str) or key not in names:
            raise ParameterError("initial_pose", key, f"joint names among {list(names)}")
        out[key] = as_float(f"initial_pose[{key!r}]", value, ParameterError)
    return out
