"""``Robot.leg_ik_clamped`` (``feedback.ik_limits = "clamp"``), on every registered robot: where the
IK reaches it is the IK bit for bit; past a limit every angle is held within its range, and past
the reach the stretched leg points at the target."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.robots import get_robot, list_robots
from zmpbench.robots.base import UnreachableError


def _limits(robot, side: str) -> np.ndarray:
    lim = robot.joint_limits()
    return np.array([lim[n] for n in robot.leg_joint_names(side)])


def _random_pose(robot, rng: np.random.Generator, side: str, spread_deg: float) -> np.ndarray:
    lim = _limits(robot, side)
    spread = math.radians(spread_deg)
    q = rng.uniform(lim[:, 0] - spread, lim[:, 1] + spread)
    pose = robot.leg_fk(side, q)
    pose[:3, 3] += rng.normal(0.0, 0.01, 3)  # some targets past the reach
    return pose


@pytest.mark.parametrize("robot_name", list_robots())
@pytest.mark.parametrize("side", ["R", "L"])
def test_clamped_ik_is_the_ik_where_it_reaches_and_holds_the_ranges_where_not(
    robot_name: str, side: str
) -> None:
    robot = get_robot(robot_name)
    lim = _limits(robot, side)
    rng = np.random.default_rng(7)
    seen = {"reached": 0, "clamped": 0}
    for _ in range(1500):
        pose = _random_pose(robot, rng, side, 15.0)
        q_c, clamped = robot.leg_ik_clamped(side, pose)
        try:
            q = robot.leg_ik(side, pose)
        except UnreachableError as exc:
            if exc.limit == "geometry":
                continue  # the final FK guard raises in both (not a limit)
            assert clamped, exc
            assert np.all(q_c >= lim[:, 0]) and np.all(q_c <= lim[:, 1]), (q_c, lim)
            seen["clamped"] += 1
            continue
        assert not clamped
        assert q_c.tobytes() == q.tobytes()
        seen["reached"] += 1
    assert seen["reached"] > 100 and seen["clamped"] > 100, seen


@pytest.mark.parametrize("robot_name", list_robots())
@pytest.mark.parametrize("offset", [(0.0, 0.0), (0.02, 0.0), (-0.015, 0.01)])
def test_past_the_reach_the_stretched_leg_points_at_the_target(
    robot_name: str, offset: tuple[float, float]
) -> None:
    """A sole target 5 cm past the reach: the knee straight, and the ankle on the line from the
    hip to the target's ankle, at the leg's length from the hip."""
    robot = get_robot(robot_name)
    side = "L"
    sole0 = robot.leg_fk(side, [0.0] * 6)[:3, 3]  # the zero pose: the sole below the hip
    hip = np.array([0.0, sole0[1], 0.0])
    h = -sole0[2] - robot.reach  # ankle-to-sole height
    target = np.eye(4)
    target[:3, 3] = hip + np.array([offset[0], offset[1], -(robot.reach + 0.05 + h)])
    with pytest.raises(UnreachableError):
        robot.leg_ik(side, target)
    q, clamped = robot.leg_ik_clamped(side, target)
    assert clamped and q[3] == 0.0
    got = robot.leg_fk(side, q)
    ankle = got[:3, 3] + got[:3, 2] * h
    want = target[:3, 3] + target[:3, 2] * h
    u, v = ankle - hip, want - hip
    assert abs(np.linalg.norm(u) - robot.reach) < 1e-9
    lim = _limits(robot, side)
    inside = np.delete((q > lim[:, 0]) & (q < lim[:, 1]), 3)  # the knee: 0, its range's end
    assert inside.all(), np.degrees(q)  # these targets need no other angle held
    np.testing.assert_allclose(u / np.linalg.norm(u), v / np.linalg.norm(v), atol=1e-9)
