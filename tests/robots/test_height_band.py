"""The CoM height band of a robot (zmpbench.robots.height), checked by round trips through the
robot's own IK and leg geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.robots import UnreachableError, get_robot
from zmpbench.robots.height import (
    KNEE,
    LIMIT_MARGIN_DEG,
    MIN_KNEE_DEG,
    com_height_band,
    support_leg_angles,
)


@pytest.fixture(scope="module", params=["hoap2", "long_leg"])
def robot_band(request):
    robot = get_robot(request.param)
    return robot, com_height_band(robot)


def _hip_ankle(robot, side, q):
    """Hip-ankle distance [m] of the leg angles ``q`` from the robot's FK (the ankle
    ``ankle_to_sole`` above the sole frame, the hip where ``q = 0`` puts the straight leg's top)."""
    sole = robot.leg_fk(side, q)
    ankle = sole[:3, 3] + sole[:3, :3] @ np.array([0.0, 0.0, robot.sole.ankle_to_sole])
    straight = robot.leg_fk(side, np.zeros(6))
    hip = straight[:3, 3] + np.array([0.0, 0.0, robot.sole.ankle_to_sole + robot.reach])
    return float(np.linalg.norm(hip - ankle))


def test_the_crouch_itself_is_the_band_zero(robot_band):
    """dz = 0 is the walking crouch: the support leg's IK gives back the standing pose's angles."""
    robot, _band = robot_band
    q0 = robot.standing_pose()
    for side in ("R", "L"):
        want = [q0[n] for n in robot.leg_joint_names(side)]
        np.testing.assert_allclose(support_leg_angles(robot, 0.0, side), want, atol=1e-9)


def test_upper_bound_is_the_knee_margin_below_the_straight_leg(robot_band):
    """A CoM at H + above gives the support knee at MIN_KNEE_DEG (to 1e-5 deg, the bisection's
    1e-9 m; never below it) through the IK, so
    the leg's hip-ankle distance is 2 l cos(knee / 2) for its equal thigh and shank (HOAP-2:
    0.1879 m of its 0.2 m reach); 0.1 mm higher the knee is straighter than that."""
    robot, band = robot_band
    for side in ("R", "L"):
        q = support_leg_angles(robot, band.above, side)
        assert MIN_KNEE_DEG <= math.degrees(q[KNEE]) < MIN_KNEE_DEG + 1e-5
        d = robot.reach * math.cos(math.radians(MIN_KNEE_DEG) / 2)
        assert _hip_ankle(robot, side, q) == pytest.approx(d, abs=1e-8)
        assert math.degrees(support_leg_angles(robot, band.above + 1e-4, side)[KNEE]) < 40.0
    if robot.name == "hoap2":
        assert d == pytest.approx(0.18794, abs=1e-5)


def test_lower_bound_is_the_first_joint_at_its_margin(robot_band):
    """A CoM at H - below leaves the named joint LIMIT_MARGIN_DEG inside its range (1e-5 deg)
    and every other joint more; 0.1 mm lower that joint has less than the margin. HOAP-2: the
    ankle pitch (-55 deg against its -60 deg) comes before the knee's 129 deg."""
    robot, band = robot_band
    side = band.lower_joint[0].upper()
    names = robot.leg_joint_names(side)
    limits = robot.joint_limits()

    def rooms(dz):
        q = support_leg_angles(robot, dz, side)
        pairs = zip(names, q, strict=True)
        return {n: math.degrees(min(a - limits[n][0], limits[n][1] - a)) for n, a in pairs}

    at = rooms(-band.below)
    assert LIMIT_MARGIN_DEG <= at[band.lower_joint] < LIMIT_MARGIN_DEG + 1e-5
    assert min(at.values()) == at[band.lower_joint]
    try:
        assert rooms(-band.below - 1e-4)[band.lower_joint] < LIMIT_MARGIN_DEG
    except UnreachableError:
        pass
    if robot.name == "hoap2":
        assert band.lower_joint.endswith("ankle_pitch")
        q = support_leg_angles(robot, -band.below, side)
        assert math.degrees(q[4]) == pytest.approx(-55.0, abs=1e-5)
        assert math.degrees(q[KNEE]) < 129.0 - LIMIT_MARGIN_DEG


def test_hoap2_numbers():
    """HOAP-2's band, as docs/robots.md states it: 41.6 mm below and 24.1 mm above H = 0.2363 m."""
    band = com_height_band(get_robot("hoap2"))
    assert band.height == pytest.approx(0.2363, abs=1e-4)
    assert band.below == pytest.approx(0.0416, abs=1e-4)
    assert band.above == pytest.approx(0.0241, abs=1e-4)


def test_a_crouch_outside_the_band_is_refused():
    """A knee margin beyond the crouch's own knee (70 deg) leaves no band: ValueError."""
    with pytest.raises(ValueError, match="outside the band"):
        com_height_band(get_robot("hoap2"), min_knee_deg=80.0)
