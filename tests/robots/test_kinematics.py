"""HOAP-2 leg kinematics: FK geometry, IK round trip, typed errors, agreement with PyBullet."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.robots.hoap2 import HoapWorld, params
from zmpbench.robots.hoap2.kinematics import (
    KinematicsError,
    UnreachableError,
    decompose_zxy,
    leg_fk,
    leg_ik,
    rot_x,
    rot_y,
    rot_z,
    whole_body_com,
)


def _random_leg_q(rng: np.random.Generator, side: str, margin_deg: float = 0.0) -> np.ndarray:
    lim = params.leg_limits_deg(side)
    return np.array(
        [
            math.radians(rng.uniform(lim[k][0] + margin_deg, lim[k][1] - margin_deg))
            for k in params.LEG_JOINT_SUFFIXES
        ]
    )


@pytest.mark.parametrize(("side", "y"), [("R", -0.039), ("L", 0.039)])
def test_zero_pose_fk_is_the_stated_lengths(side: str, y: float) -> None:
    """V6: hip +-0.039 m in y, thigh 0.1 + shank 0.1 + ankle-to-sole 0.037 = 0.237 m below the hip."""
    t = leg_fk(side, [0.0] * 6)
    np.testing.assert_allclose(t[:3, 3], [0.0, y, -0.237], atol=1e-15)
    np.testing.assert_allclose(t[:3, :3], np.eye(3), atol=1e-15)


@pytest.mark.parametrize("side", ["R", "L"])
def test_fk_ik_round_trip(side: str) -> None:
    rng = np.random.default_rng(20240613 if side == "R" else 1234)
    for _ in range(200):
        q = _random_leg_q(rng, side)
        target = leg_fk(side, q)
        q_ik = leg_ik(side, target)
        back = leg_fk(side, q_ik)
        assert np.abs(back[:3, 3] - target[:3, 3]).max() < 1e-9
        assert np.abs(back[:3, :3] - target[:3, :3]).max() < 1e-9
        np.testing.assert_allclose(q_ik, q, atol=1e-8)


def test_ik_too_far_raises_with_target_in_message() -> None:
    t = np.eye(4)
    t[:3, 3] = [0.0, -0.039, -0.30]
    with pytest.raises(UnreachableError) as ei:
        leg_ik("R", t)
    e = ei.value
    assert isinstance(e, KinematicsError) and isinstance(e, ValueError)
    assert e.side == "R" and e.limit == "reach"
    assert "-0.300000" in str(e) and "reach" in str(e)
    np.testing.assert_array_equal(e.target, t)


def test_ik_knee_limit_raises() -> None:
    t = np.eye(4)
    t[:3, 3] = [0.0, 0.039, -0.037 - 0.04]  # ankle 4 cm below the hip: knee ~157 deg > 129
    with pytest.raises(UnreachableError) as ei:
        leg_ik("L", t)
    assert ei.value.limit == "knee" and "129" in str(ei.value)


def test_ik_joint_limit_raises_naming_the_joint() -> None:
    t = leg_fk("R", [0.0, 0.0, -0.6, 1.2, -0.6, 0.0])
    t[:3, :3] = rot_x(math.radians(40.0))  # foot rolled 40 deg: ankle roll beyond +-24 deg
    with pytest.raises(UnreachableError) as ei:
        leg_ik("R", t)
    assert ei.value.limit.startswith("rleg_")
    assert "outside" in str(ei.value)


def test_ik_never_clips_the_straight_leg() -> None:
    t = leg_fk("R", [0.0] * 6)
    np.testing.assert_allclose(leg_ik("R", t), 0.0, atol=1e-7)
    t[2, 3] -= 1e-6
    with pytest.raises(UnreachableError):
        leg_ik("R", t)


def test_decompose_zxy_round_trip() -> None:
    rng = np.random.default_rng(7)
    for _ in range(50):
        a, b, c = rng.uniform(-1.5, 1.5, 3)
        r = rot_z(a) @ rot_x(b) @ rot_y(c)
        np.testing.assert_allclose(decompose_zxy(r), (a, b, c), atol=1e-12)


@pytest.fixture(scope="module")
def world() -> HoapWorld:
    with HoapWorld() as w:
        yield w


def test_fk_matches_pybullet_link_poses(world: HoapWorld) -> None:
    rng = np.random.default_rng(99)
    c = world.client
    for _ in range(20):
        for side in ("R", "L"):
            q = _random_leg_q(rng, side)
            for n, a in zip(params.leg_joint_names(side), q, strict=True):
                c.resetJointState(world.robot, world.joint_index[n], a)
            rel = np.linalg.inv(world.base_pose()) @ world.link_pose(f"{side}LEGEE")
            np.testing.assert_allclose(rel, leg_fk(side, q), atol=1e-6)  # PyBullet: ~1e-7


def test_whole_body_com_matches_pybullet(world: HoapWorld) -> None:
    rng = np.random.default_rng(5)
    c = world.client
    for _ in range(10):
        q = {}
        for lk in params.LINKS:
            if lk.joint_type == "revolute":
                lo, hi = lk.limit_rad
                q[lk.joint] = rng.uniform(lo, hi)
                c.resetJointState(world.robot, world.joint_index[lk.joint], q[lk.joint])
        expected = world.base_pose() @ np.r_[whole_body_com(q), 1.0]
        np.testing.assert_allclose(world.com(), expected[:3], atol=1e-7)
