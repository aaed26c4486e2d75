"""``feedback.ik_limits``: ``"stop"`` ends a walk whose leg target is past the leg's limits as an
IK stop; ``"clamp"`` holds the targets within the limits and walks on, counting the knots."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots import Robot, get_robot
from zmpbench.sim import paper_plan, simulate_walk
from zmpbench.sim.controller import WalkingController
from zmpbench.sim.disturbances import ImpulsePush
from zmpbench.sim.settings import WalkSettings


def _walk(ik_limits: str, impulse: float | None):
    pushes = () if impulse is None else (ImpulsePush(impulse, 90.0, 2, "early_single"),)
    settings = WalkSettings().replace({
        "engine": "mujoco", "feedback.mode": "replan", "feedback.ik_limits": ik_limits,
        "disturbances.impulses": pushes,
    })  # fmt: skip
    return simulate_walk(paper_plan(n_steps=4), "linear_mpc", settings=settings)


@pytest.mark.slow
def test_a_clamped_walk_goes_on_where_the_stopping_one_stops_and_is_the_same_unpushed():
    """MuJoCo, linear_mpc re-planning, 4 steps: a 1.5 N s push to the left early in the second
    swing takes the stance hip roll past its range (an IK stop at 4.7 s); clamped, the walk goes
    on past that (it falls 1.6 s later: holding the hip within its range does not recover the
    push) with its clamped knots counted. Unpushed, no target needs clamping and the two modes
    walk the same walk bit for bit."""
    stop, clamp = _walk("stop", 1.5), _walk("clamp", 1.5)
    assert not stop.completed and stop.fall_reason.startswith("ik:") and not stop.fell
    assert stop.ik_clamped_knots == 0
    assert clamp.ik_clamped_knots > 0 and not str(clamp.fall_reason).startswith("ik:")
    assert clamp.completed or clamp.time_of_fall > stop.time_of_fall + 0.5
    free_stop, free_clamp = _walk("stop", None), _walk("clamp", None)
    assert free_clamp.ik_clamped_knots == 0 and free_stop.completed
    for name in ("com", "zmp", "joint_angles", "pad_forces"):
        assert np.array_equal(getattr(free_stop, name), getattr(free_clamp, name), equal_nan=True)


def test_clamp_needs_a_robot_with_a_clamped_ik(monkeypatch):
    robot = get_robot()
    monkeypatch.setattr(type(robot), "leg_ik_clamped", Robot.leg_ik_clamped)
    with pytest.raises(ParameterError) as err:
        WalkingController(paper_plan(n_steps=1), "convolution_sum",
                          settings=WalkSettings().replace({"feedback.ik_limits": "clamp"}))  # fmt: skip
    assert err.value.name == "feedback.ik_limits" and "leg_ik_clamped" in str(err.value)
