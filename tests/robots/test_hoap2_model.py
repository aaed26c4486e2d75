"""HOAP-2 model: URDF structure, masses, limits, CoM heights, determinism, generated file."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from zmpbench.robots.hoap2 import HoapWorld, params
from zmpbench.robots.hoap2.build_urdf import URDF_PATH, build_urdf
from zmpbench.robots.hoap2.kinematics import leg_fk, rot_x, rot_y, rot_z, whole_body_com

# Documented in docs/hoap2_model.md (measured on this model).
STAND_COM_HEIGHT_M = 0.2658  # straight legs, arms down
WALK_COM_HEIGHT_M = 0.2560  # Webots walking crouch (hip -20, knee 40, ankle -22 deg)


@pytest.fixture(scope="module")
def world() -> HoapWorld:
    with HoapWorld() as w:
        yield w


def test_urdf_loads_with_25_revolute_joints(world: HoapWorld) -> None:
    c = world.client
    kinds = [c.getJointInfo(world.robot, j)[2] for j in range(c.getNumJoints(world.robot))]
    assert kinds.count(p.JOINT_REVOLUTE) == 25
    assert set(kinds) == {p.JOINT_REVOLUTE, p.JOINT_FIXED}
    assert len(params.JOINT_NAMES) == 25


@pytest.mark.parametrize("side", ["R", "L"])
def test_leg_joint_order_and_axes(world: HoapWorld, side: str) -> None:
    """Real robot order: hip yaw Z, roll X, pitch Y, knee Y, ankle pitch Y, ankle roll X."""
    names = params.leg_joint_names(side)
    idx = [world.joint_index[n] for n in names]
    assert idx == sorted(idx) and idx == list(range(idx[0], idx[0] + 6))
    rot = {"Z": rot_z, "X": rot_x, "Y": rot_y}
    c = world.client
    for name, axis in zip(names, ["Z", "X", "Y", "Y", "Y", "X"], strict=True):
        j = world.joint_index[name]
        parent = c.getJointInfo(world.robot, j)[16]
        c.resetJointState(world.robot, j, 0.3)
        child_frame = world.link_pose(c.getJointInfo(world.robot, j)[12].decode())
        parent_frame = (
            world.base_pose()
            if parent == -1
            else world.link_pose(c.getJointInfo(world.robot, parent)[12].decode())
        )
        rel = np.linalg.inv(parent_frame)[:3, :3] @ child_frame[:3, :3]
        c.resetJointState(world.robot, j, 0.0)
        np.testing.assert_allclose(rel, rot[axis](0.3), atol=1e-6)


def test_total_mass_is_the_stated_choice(world: HoapWorld) -> None:
    """V6 table (6.243 kg) with the Webots chest (2.37622 instead of 1.59374 kg) and hands (2 x 0.0472)."""
    v6_sum = (
        6.2431648  # sum of the 25 V6 link masses listed in parameters.yaml ("sums to 6.243 kg")
    )
    expected = v6_sum - 1.59374 + 2.37622 + 2 * 0.0472
    assert params.TOTAL_MASS_KG == pytest.approx(sum(lk.mass for lk in params.LINKS), abs=1e-12)
    assert params.TOTAL_MASS_KG == pytest.approx(expected, abs=1e-9)
    assert world.total_mass == pytest.approx(params.TOTAL_MASS_KG, abs=1e-9)


def test_inertias_are_physical_and_pybullet_keeps_the_full_tensor(world: HoapWorld) -> None:
    for lk in params.LINKS:
        if lk.mass == 0:
            continue
        ev = np.linalg.eigvalsh(lk.inertia.matrix())
        assert ev.min() > 0, lk.name
        assert ev[0] + ev[1] >= ev[2] * (1 - 1e-9), lk.name  # triangle inequality
        info = world.client.getDynamicsInfo(world.robot, world.link_index[lk.name])
        np.testing.assert_allclose(sorted(info[2]), ev, rtol=1e-4, atol=1e-9, err_msg=lk.name)


def test_joint_limits_in_urdf_match_params(world: HoapWorld) -> None:
    for lk in params.LINKS:
        if lk.joint_type != "revolute":
            continue
        info = world.client.getJointInfo(world.robot, world.joint_index[lk.joint])
        lo, hi = lk.limit_rad
        assert (info[8], info[9]) == pytest.approx((lo, hi), abs=1e-12)
        assert info[10] == params.MAX_TORQUE_NM and info[11] == params.MAX_VELOCITY_RAD_S


def test_left_leg_limits_allow_the_mirrored_motion() -> None:
    """Mirroring a right-leg pose (negate yaw, roll, ankle roll) must stay within the left limits."""
    rl, ll = params.leg_limits_deg("R"), params.leg_limits_deg("L")
    for k in params.LEG_JOINT_SUFFIXES:
        sign = -1.0 if k in ("hip_yaw", "hip_roll", "ankle_roll") else 1.0
        for a in np.linspace(*rl[k], 7):
            assert ll[k][0] <= sign * a <= ll[k][1], (k, a)
    # and the mirrored pose is the mirror image
    q = np.radians([-20.0, -25.0, -40.0, 60.0, -15.0, 10.0])
    qm = q * np.array([-1, -1, 1, 1, 1, -1])
    m = np.diag([1.0, -1.0, 1.0])
    tr, tl = leg_fk("R", q), leg_fk("L", qm)
    np.testing.assert_allclose(tl[:3, 3], m @ tr[:3, 3], atol=1e-12)
    np.testing.assert_allclose(tl[:3, :3], m @ tr[:3, :3] @ m, atol=1e-12)
    # the recorded walk's left hip roll reaches +15.4 deg (outward), beyond the unmirrored +15 limit
    assert ll["hip_roll"] == (-15.0, 30.0) and rl["hip_roll"] == (-30.0, 15.0)


@pytest.mark.parametrize(
    ("pose", "height"),
    [(params.stand_pose, STAND_COM_HEIGHT_M), (params.walk_pose, WALK_COM_HEIGHT_M)],
)
def test_com_height_standing(pose, height: float) -> None:  # noqa: ANN001
    q = pose()
    with HoapWorld() as w:
        w.reset_pose(q)
        w.step(1000)
        sole_z = 0.5 * (w.link_pose("RLEGEE")[2, 3] + w.link_pose("LLEGEE")[2, 3])
        assert w.com()[2] - sole_z == pytest.approx(height, abs=1e-3)
        np.testing.assert_allclose(
            w.com(), (w.base_pose() @ np.r_[whole_body_com(w.joint_angles()), 1.0])[:3], atol=1e-7
        )
        # standing still, upright, soles flat
        assert abs(math.degrees(math.acos(w.link_pose("RLEGEE")[2, 2]))) < 0.5


def test_same_inputs_same_numbers() -> None:
    out = []
    for _ in range(2):
        with HoapWorld() as w:
            w.reset_pose(params.walk_pose())
            q = params.walk_pose()
            q["rleg_hip_roll"] = 0.1
            q["lleg_hip_roll"] = 0.1
            w.set_joint_targets(q)
            w.step(300)
            out.append((w.com(), np.array(list(w.joint_angles().values())), w.foot_forces()["R"]))
    for a, b in zip(out[0], out[1], strict=True):
        assert np.array_equal(a, b)


def test_worlds_have_their_own_clients() -> None:
    with HoapWorld() as a, HoapWorld() as b:
        assert a.client._client != b.client._client
        a.reset_pose(params.stand_pose(), (0.5, 0.0, 0.0))
        assert b.base_pose()[0, 3] != pytest.approx(a.base_pose()[0, 3])


def test_shipped_urdf_equals_builder_output() -> None:
    assert URDF_PATH.read_text() == build_urdf(), "run python -m zmpbench.robots.hoap2.build_urdf"


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan")])
def test_world_rejects_bad_timestep(dt: float) -> None:
    from zmpbench.errors import ValidationError

    with pytest.raises(ValidationError, match=r"timestep = .*(positive|finite)"):
        HoapWorld(timestep=dt)
