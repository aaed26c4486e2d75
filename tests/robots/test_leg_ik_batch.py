"""``Robot.leg_ik_many`` (the walk's IK ahead, all knots at once) against ``Robot.leg_ik`` pose by
pose, on every registered robot: the same angles bit for bit and the same first error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.robots import get_robot, list_robots
from zmpbench.robots.base import Robot, UnreachableError


def _poses(robot, side: str, n: int, spread_deg: float, seed: int) -> np.ndarray:
    lim = robot.joint_limits()
    lim = np.array([lim[name] for name in robot.leg_joint_names(side)])
    rng = np.random.default_rng(seed)
    spread = math.radians(spread_deg)
    out = []
    for _ in range(n):
        pose = robot.leg_fk(side, rng.uniform(lim[:, 0] - spread, lim[:, 1] + spread))
        pose[:3, 3] += rng.normal(0.0, 0.005, 3)  # some past the reach or the FK guard
        out.append(pose)
    return np.array(out)


def _one_by_one(robot, side: str, poses: np.ndarray):
    return Robot.leg_ik_many(robot, side, poses)  # the base class: leg_ik in a loop


@pytest.mark.parametrize("robot_name", list_robots())
@pytest.mark.parametrize("side", ["R", "L"])
def test_many_is_one_by_one_bit_for_bit_up_to_the_first_error(robot_name: str, side: str) -> None:
    robot = get_robot(robot_name)
    poses = _poses(robot, side, 4000, spread_deg=0.0, seed=3)
    reachable = []
    for pose in poses:  # the reachable ones, to compare a long run of solutions
        try:
            robot.leg_ik(side, pose)
            reachable.append(pose)
        except UnreachableError:
            pass
    reachable = np.array(reachable)
    assert len(reachable) > 500
    q, exc = robot.leg_ik_many(side, reachable)
    ref, ref_exc = _one_by_one(robot, side, reachable)
    assert exc is None and ref_exc is None
    assert q.tobytes() == ref.tobytes()
    # the whole stack, errors included: the prefix and the first error are the loop's
    for seed in range(5):
        mixed = _poses(robot, side, 300, spread_deg=10.0, seed=10 + seed)
        q, exc = robot.leg_ik_many(side, mixed)
        ref, ref_exc = _one_by_one(robot, side, mixed)
        assert q.tobytes() == ref.tobytes()
        assert (exc is None) == (ref_exc is None)
        if exc is not None:
            assert str(exc) == str(ref_exc) and exc.side == ref_exc.side
            assert len(q) < len(mixed)


@pytest.mark.parametrize("robot_name", list_robots())
def test_bad_stacks_are_value_errors(robot_name: str) -> None:
    robot = get_robot(robot_name)
    with pytest.raises(ValueError, match=r"\(n, 4, 4\)"):
        robot.leg_ik_many("R", np.eye(4))
    poses = np.repeat(robot.leg_fk("R", np.zeros(6))[None], 3, axis=0)
    poses[1, :3, :3] *= 2.0  # not a rotation: the scalar IK's error, at that pose
    with pytest.raises(ValueError, match="rotation"):
        robot.leg_ik_many("R", poses)
