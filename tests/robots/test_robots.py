"""The Robot seam: every registered robot (HOAP-2, the long-leg variant, any plug-in) against the
contract of :mod:`zmpbench.robots.base`, and the registry that finds them."""

from __future__ import annotations

import importlib
import itertools
import math

import numpy as np
import pybullet as p
import pytest
from pybullet_utils.bullet_client import BulletClient
from scipy.spatial.transform import Rotation

import zmpbench.robots as robots
from zmpbench.errors import ParameterError, UnknownNameError, UnknownRobotError
from zmpbench.robots import (
    FootstepRegion,
    KinematicsError,
    Robot,
    UnreachableError,
    get_robot,
    list_robots,
    register_robot,
)
from zmpbench.robots.biped import BipedRobot
from zmpbench.robots.reach import (
    REGION_MARGIN,
    SOLE_GAP,
    _farthest,
    double_support_pose,
    landing_reachable,
)

BUILT_IN = ("hoap2", "long_leg")
ROBOTS = list_robots()
#: Each robot's URDF builder module (a robot without one here fails test_every_robot_has_a_builder).
BUILDERS = {
    "hoap2": "zmpbench.robots.hoap2.build_urdf",
    "long_leg": "zmpbench.robots.long_leg.build_urdf",
}


def test_built_in_robots_are_registered_through_entry_points() -> None:
    assert set(BUILT_IN) <= set(ROBOTS), (
        "the entry points of pyproject.toml are not in the installed metadata: "
        "run `pip install -e .` again"
    )


# -- registry -------------------------------------------------------------------------------------
def test_get_robot_default_and_cache() -> None:
    r = get_robot()
    assert r.name == "hoap2" and isinstance(r, Robot)
    assert get_robot("hoap2") is r


def test_unknown_robot_error_names_the_known_ones() -> None:
    with pytest.raises(UnknownRobotError) as ei:
        get_robot("hoap3")
    e = ei.value
    assert isinstance(e, UnknownNameError) and isinstance(e, KeyError)
    assert e.kind == "robot" and e.name == "hoap3" and e.known == ROBOTS
    assert str(e).startswith("unknown robot 'hoap3'; known robots: ")
    assert "long_leg" in str(e)


def test_unknown_robot_error_without_robots_says_how_to_register_them() -> None:
    assert "pip install -e ." in str(UnknownRobotError("hoap2", []))


def test_register_robot_at_run_time_replaces_the_cached_instance() -> None:
    class _Tall(type(get_robot("long_leg"))):
        name = "_test_tall"

    try:
        assert register_robot(_Tall) is _Tall
        a = get_robot("_test_tall")
        assert isinstance(a, _Tall) and "_test_tall" in list_robots()
        register_robot(_Tall)
        assert get_robot("_test_tall") is not a
    finally:
        robots._registry.pop("_test_tall", None)
        robots._instances.pop("_test_tall", None)
    with pytest.raises(TypeError):
        register_robot(dict)  # type: ignore[arg-type]


def test_kinematics_errors_are_robot_neutral_and_re_exported() -> None:
    from zmpbench.robots import base
    from zmpbench.robots.hoap2 import kinematics as hoap2_kin

    assert robots.UnreachableError is base.UnreachableError is hoap2_kin.UnreachableError
    assert robots.KinematicsError is base.KinematicsError is hoap2_kin.KinematicsError
    assert issubclass(UnreachableError, KinematicsError) and issubclass(
        UnreachableError, ValueError
    )


@pytest.mark.parametrize("name", ROBOTS)
def test_robot_is_immutable(name: str) -> None:
    r = get_robot(name)
    with pytest.raises(AttributeError):
        r.hip_spacing = 1.0  # type: ignore[misc]
    r.joint_limits()["rleg_knee"] = (0.0, 0.0)  # a copy
    assert r.joint_limits()["rleg_knee"] != (0.0, 0.0)


# -- kinematics -----------------------------------------------------------------------------------
def _leg_grid(r: Robot, side: str) -> list[np.ndarray]:
    """Leg angles on a grid inside the joint ranges (3 per joint, 5 % in from the ends; the knee
    at least 10 deg bent, off the straight-leg singularity)."""
    lim = r.joint_limits()
    axes = []
    for n in r.leg_joint_names(side):
        lo, hi = lim[n]
        m = 0.05 * (hi - lo)
        if n.endswith("knee"):
            lo = max(lo, math.radians(10.0))
        axes.append((lo + m, 0.5 * (lo + hi), hi - m))
    return [np.array(q) for q in itertools.product(*axes)]


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("side", ["R", "L"])
def test_fk_ik_round_trip_on_a_grid(name: str, side: str) -> None:
    r = get_robot(name)
    for q in _leg_grid(r, side):
        target = r.leg_fk(side, q)
        q_ik = r.leg_ik(side, target)
        np.testing.assert_allclose(r.leg_fk(side, q_ik), target, atol=1e-9, rtol=0)
        np.testing.assert_allclose(q_ik, q, atol=1e-7)


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("side", ["R", "L"])
def test_zero_pose_is_the_stated_lengths_and_ik_stops_at_reach(name: str, side: str) -> None:
    r = get_robot(name)
    hip_y = (-0.5 if side == "R" else 0.5) * r.hip_spacing
    straight = r.leg_fk(side, [0.0] * 6)
    np.testing.assert_allclose(
        straight[:3, 3], [0.0, hip_y, -(r.reach + r.sole.ankle_to_sole)], atol=1e-15
    )
    np.testing.assert_allclose(r.leg_ik(side, straight), 0.0, atol=1e-7)
    hip = np.array([0.0, hip_y, 0.0])
    for direction in ([0.0, 0.0, -1.0], [0.3, 0.0, -1.0], [-0.2, 0.3, -1.0], [0.0, -0.4, -1.0]):
        u = np.asarray(direction) / np.linalg.norm(direction)
        for scale, reachable in ((0.999, True), (1.0 + 1e-6, False)):
            t = np.eye(4)  # sole level, ankle at scale * reach from the hip along u
            t[:3, 3] = hip + scale * r.reach * u - [0.0, 0.0, r.sole.ankle_to_sole]
            if reachable:
                try:
                    r.leg_ik(side, t)
                except UnreachableError as exc:
                    assert exc.limit != "reach", exc  # another limit may bind, not the reach
            else:
                with pytest.raises(UnreachableError) as ei:
                    r.leg_ik(side, t)
                assert ei.value.limit == "reach" and ei.value.side == side


# -- poses ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ROBOTS)
def test_standing_pose_is_inside_the_joint_limits(name: str) -> None:
    r = get_robot(name)
    q, lim = r.standing_pose(), r.joint_limits()
    assert tuple(q) == r.joint_names == tuple(lim)
    for n, a in q.items():
        assert lim[n][0] <= a <= lim[n][1], (n, math.degrees(a), lim[n])
    assert q["rleg_knee"] > 0.0 and q == r.crouch_pose()


@pytest.mark.parametrize("name", ROBOTS)
def test_crouch_pose_rejects_knees_outside_the_knee_range(name: str) -> None:
    r = get_robot(name)
    hi = math.degrees(r.joint_limits()["rleg_knee"][1])
    with pytest.raises(ParameterError, match="knee_deg"):
        r.crouch_pose(hi + 1.0)
    with pytest.raises(ParameterError, match="pelvis_pitch_deg"):
        r.crouch_pose(70.0, 31.0)


def _level_base(r: Robot) -> tuple[dict[str, float], np.ndarray, float]:
    """The standing pose, the pelvis pose that puts its right sole level at z = 0, and H."""
    q = r.standing_pose()
    h, offset, tilt = r.walking_com_height()
    np.testing.assert_array_equal(offset, r.whole_body_com(q))
    base = np.eye(4)
    base[:3, :3] = tilt
    base[:3, 3] = -tilt @ r.link_poses(q)[r.sole_link("R")][:3, 3]
    return q, base, h


@pytest.mark.parametrize("name", ROBOTS)
def test_walking_com_height_is_the_com_above_the_level_soles(name: str) -> None:
    """A round trip: put the pelvis at the returned tilt with the right sole on z = 0; both
    soles are then level on z = 0 and the model CoM is H above them."""
    r = get_robot(name)
    q, base, h = _level_base(r)
    frames = r.link_poses(q, base)
    for side in ("R", "L"):
        sole = frames[r.sole_link(side)]
        np.testing.assert_allclose(sole[:3, :3], np.eye(3), atol=1e-12)
        assert sole[2, 3] == pytest.approx(0.0, abs=1e-12)
    assert r.whole_body_com(q, base)[2] == pytest.approx(h, abs=1e-12)


def test_hoap2_walking_com_height_is_the_documented_one() -> None:
    """H = 0.2363 m: docs/simulation.md (initial pose and CoM height rows) and the controller's
    ``walking_com_height`` docstring."""
    assert get_robot("hoap2").walking_com_height()[0] == pytest.approx(0.2363, abs=1e-4)


def test_hoap2_robot_is_the_hoap2_kinematics_module() -> None:
    from zmpbench.robots.hoap2 import kinematics as kin

    r = get_robot("hoap2")
    rng = np.random.default_rng(3)
    for side in ("R", "L"):
        for q in _leg_grid(r, side)[::37]:
            t = kin.leg_fk(side, q)
            assert r.leg_fk(side, q).tobytes() == t.tobytes()
            assert r.leg_ik(side, t).tobytes() == kin.leg_ik(side, t).tobytes()
    q = {n: rng.uniform(*lim) for n, lim in r.joint_limits().items()}
    assert r.whole_body_com(q).tobytes() == kin.whole_body_com(q).tobytes()


# -- URDF and PyBullet ----------------------------------------------------------------------------
def test_every_robot_has_a_builder() -> None:
    assert set(ROBOTS) - set(BUILDERS) == set(), "add the robot's URDF builder to BUILDERS"


@pytest.mark.parametrize("name", ROBOTS)
def test_committed_urdf_equals_the_builders_output(name: str) -> None:
    r = get_robot(name)
    builder = importlib.import_module(BUILDERS[name])
    assert r.urdf_path == builder.URDF_PATH
    assert r.urdf_path.read_text() == builder.build_urdf(), f"run python -m {BUILDERS[name]}"


def _pose_matrix(pos, quat) -> np.ndarray:  # noqa: ANN001
    t = np.eye(4)
    t[:3, :3] = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    t[:3, 3] = pos
    return t


class _Loaded:
    """A robot's URDF loaded in its own PyBullet DIRECT client."""

    def __init__(self, r: Robot) -> None:
        self.c = BulletClient(connection_mode=p.DIRECT)
        self.body = self.c.loadURDF(str(r.urdf_path), flags=p.URDF_USE_INERTIA_FROM_FILE)
        n = self.c.getNumJoints(self.body)
        self.info = [self.c.getJointInfo(self.body, j) for j in range(n)]
        self.joint = {i[1].decode(): i[0] for i in self.info if i[2] == p.JOINT_REVOLUTE}
        self.link = {i[12].decode(): i[0] for i in self.info}
        self.masses = [self.c.getDynamicsInfo(self.body, j)[0] for j in range(-1, n)]
        dyn = self.c.getDynamicsInfo(self.body, -1)
        self.base_inertial = _pose_matrix(dyn[3], dyn[4])  # the pelvis CoM frame in ROOT

    def set_pose(self, q: dict[str, float], base: np.ndarray) -> None:
        t = base @ self.base_inertial
        quat = Rotation.from_matrix(t[:3, :3]).as_quat()  # (x, y, z, w), as PyBullet's
        self.c.resetBasePositionAndOrientation(self.body, t[:3, 3], quat)
        for n, a in q.items():
            self.c.resetJointState(self.body, self.joint[n], a)

    def com(self) -> np.ndarray:
        pos = [np.array(self.c.getBasePositionAndOrientation(self.body)[0])]
        for j in range(len(self.info)):
            pos.append(np.array(self.c.getLinkState(self.body, j, computeForwardKinematics=1)[0]))
        m = np.array(self.masses)
        return (m[:, None] * np.array(pos)).sum(axis=0) / m.sum()

    def link_frame(self, name: str) -> np.ndarray:
        st = self.c.getLinkState(self.body, self.link[name], computeForwardKinematics=1)
        return _pose_matrix(st[4], st[5])


@pytest.fixture(scope="module", params=ROBOTS)
def loaded(request: pytest.FixtureRequest):  # noqa: ANN201
    r = get_robot(request.param)
    world = _Loaded(r)
    yield r, world
    world.c.disconnect()


def test_urdf_loads_with_the_joints_limits_and_mass(loaded) -> None:  # noqa: ANN001
    r, w = loaded
    assert tuple(w.joint) == r.joint_names
    lim = r.joint_limits()
    for n, j in w.joint.items():
        info = w.info[j]
        assert (info[8], info[9]) == pytest.approx(lim[n], abs=1e-12)
        assert (info[10], info[11]) == (r.max_torque, r.max_velocity)
    assert sum(w.masses) == pytest.approx(r.total_mass, abs=1e-12)
    if not isinstance(r, BipedRobot):
        return  # the rest needs a BipedDescription
    description_mass = sum(
        mp.mass for leg in (r.description.right_leg, r.description.left_leg) for mp in leg
    ) + sum(lk.mass for lk in (r.description.pelvis, *r.description.upper_body))
    assert r.total_mass == pytest.approx(description_mass, abs=1e-12)
    for side in ("R", "L"):
        for link in (r.sole_link(side), *r.foot_links(side), *r.pad_links(side)):
            assert link in w.link, link
        assert len(r.pad_links(side)) == len(r.sole.pad_names) == len(r.sole.pad_offsets)


def test_inertias_are_physical_and_pybullet_keeps_them(loaded) -> None:  # noqa: ANN001
    r, w = loaded
    if not isinstance(r, BipedRobot):
        pytest.skip("needs a BipedRobot's link table")
    for lk in r.links:
        if lk.mass == 0.0:
            continue
        ev = np.linalg.eigvalsh(lk.inertia.matrix())
        assert ev.min() > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-9), lk.name
        j = -1 if lk.parent is None else w.link[lk.name]
        info = w.c.getDynamicsInfo(w.body, j)
        np.testing.assert_allclose(sorted(info[2]), ev, rtol=1e-4, atol=1e-9, err_msg=lk.name)


def test_model_com_equals_pybullets_at_the_standing_pose(loaded) -> None:  # noqa: ANN001
    r, w = loaded
    q, base, h = _level_base(r)
    w.set_pose(q, base)
    np.testing.assert_allclose(w.com(), r.whole_body_com(q, base), atol=1e-9, rtol=0)
    # and PyBullet's own forward kinematics puts the soles level on z = 0, the CoM H above
    for side in ("R", "L"):
        sole = w.link_frame(r.sole_link(side))
        assert sole[2, 3] == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose(sole[:3, :3], np.eye(3), atol=1e-9)
    assert w.com()[2] == pytest.approx(h, abs=1e-9)


def test_model_link_poses_equal_pybullets_at_a_random_pose(loaded) -> None:  # noqa: ANN001
    r, w = loaded
    rng = np.random.default_rng(11)
    q = {n: rng.uniform(*lim) for n, lim in r.joint_limits().items()}
    base = np.eye(4)
    base[:3, 3] = (0.1, -0.2, 0.4)
    w.set_pose(q, base)
    frames = r.link_poses(q, base)
    for side in ("R", "L"):
        for link in (r.sole_link(side), *r.pad_links(side)):
            # PyBullet composes link frames (not the CoMs) through the principal-axis frames it
            # finds for the full inertia tensors (URDF_USE_INERTIA_FROM_FILE): ~1e-7 rad off,
            # a few 1e-9 m at the soles
            f = w.link_frame(link)
            np.testing.assert_allclose(f[:3, 3], frames[link][:3, 3], atol=1e-7, rtol=0)
            np.testing.assert_allclose(f[:3, :3], frames[link][:3, :3], atol=1e-6, rtol=0)
    np.testing.assert_allclose(w.com(), r.whole_body_com(q, base), atol=1e-9, rtol=0)


# -- footstep region ------------------------------------------------------------------------------
def _corners(reg: FootstepRegion) -> list[tuple[float, ...]]:
    return list(itertools.product(reg.x, reg.y, reg.yaw, reg.z))


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("name", ROBOTS)
def test_footstep_region_contains_the_paper_step_and_keeps_the_soles_apart(name: str) -> None:
    r = get_robot(name)
    reg = r.footstep_region()
    assert reg is r.footstep_region()  # derived once
    assert reg.contains(0.1, 0.078) and reg.contains(0.0, r.hip_spacing)
    assert reg.x[0] < 0 < reg.x[1] and reg.yaw[0] < 0 < reg.yaw[1] and reg.z[0] < 0 < reg.z[1]
    # two soles at the region's inner edge, turned by its largest yaw, do not overlap
    yaw = max(abs(a) for a in reg.yaw)
    w, length = r.sole.width, r.sole.length
    half_y = w / 2 * math.cos(yaw) + length / 2 * math.sin(yaw)  # the turned sole's half-width
    assert reg.y[0] - w / 2 - half_y >= SOLE_GAP - 1e-12


@pytest.mark.parametrize("name", ROBOTS)
def test_footstep_region_corners_are_reached_at_the_walking_height(name: str) -> None:
    """At every corner, for both support feet and CoM phases 0.2 / 0.5 / 0.8: the leg IK result,
    put through the model's forward kinematics, has the support sole centre at the origin and
    the landing sole centre at the corner (flat, turned by its yaw), the pelvis at the walking
    crouch's CoM offset H above the lower foot (plus the controller's rise share)."""
    r = get_robot(name)
    walking = r.walking_com_height()
    h, offset, tilt = walking
    ahead = np.array([r.sole.centre_ahead, 0.0, 0.0, 1.0])
    lim = r.joint_limits()
    for dx, dy, dyaw, dz in _corners(r.footstep_region()):
        for support, phase in itertools.product(("R", "L"), (0.2, 0.5, 0.8)):
            sign = 1.0 if support == "R" else -1.0
            swing = "L" if support == "R" else "R"
            q, pelvis = double_support_pose(
                r, dx, dy, dyaw, dz, phase=phase, support=support, walking=walking
            )
            assert all(lim[n][0] - 1e-9 <= a <= lim[n][1] + 1e-9 for n, a in q.items())
            frames = r.link_poses(q, pelvis)
            feet = ((support, (0.0, 0.0, 0.0), 0.0), (swing, (dx, sign * dy, dz), sign * dyaw))
            for side, pos, yaw in feet:
                sole = frames[r.sole_link(side)]
                np.testing.assert_allclose((sole @ ahead)[:3], pos, atol=1e-9)
                np.testing.assert_allclose(sole[:3, :3], _rz(yaw), atol=1e-9)
            com_target = pelvis[:3, :3] @ offset + pelvis[:3, 3]
            assert com_target[2] == pytest.approx(min(0.0, dz) + 0.35 * abs(dz) + h, abs=1e-12)
            np.testing.assert_allclose(pelvis[:3, :3], _rz(sign * dyaw / 2) @ tilt, atol=1e-12)


@pytest.mark.parametrize("name", ROBOTS)
def test_footstep_region_keeps_the_stated_margin_along_x(name: str) -> None:
    """Steps 1-2 of the derivation: the static reach straight ahead is x_max / (1 - margin)
    (the later steps only shrink the other axes for HOAP-2-like robots)."""
    r = get_robot(name)
    reg = r.footstep_region()
    walking = r.walking_com_height()
    reach_x = _farthest(r, np.array([0.0, r.hip_spacing, 0.0, 0.0]), 0, 1.0, walking)
    assert reg.x[1] == pytest.approx((1 - REGION_MARGIN) * reach_x, rel=1e-12)
    assert landing_reachable(r, reach_x - 2e-4, r.hip_spacing, walking=walking) is None
    assert landing_reachable(r, reach_x + 2e-4, r.hip_spacing, walking=walking) is not None


# -- the second robot -----------------------------------------------------------------------------
def test_long_leg_is_hoap2_with_longer_heavier_legs() -> None:
    hoap2, long_leg = get_robot("hoap2"), get_robot("long_leg")
    assert isinstance(long_leg, BipedRobot) and type(long_leg) is not type(hoap2)
    assert long_leg.reach >= 1.15 * hoap2.reach
    assert long_leg.description.thigh == long_leg.description.shank == 0.12
    legs = sum(
        leg[i].mass
        for leg in (hoap2.description.right_leg, hoap2.description.left_leg)
        for i in (2, 3)
    )
    assert long_leg.total_mass == pytest.approx(hoap2.total_mass + 0.2 * legs, abs=1e-12)
    assert long_leg.sole == hoap2.sole and long_leg.hip_spacing == hoap2.hip_spacing
    assert long_leg.standing_pose() == hoap2.standing_pose()
    h_long, h_hoap2 = long_leg.walking_com_height()[0], hoap2.walking_com_height()[0]
    assert h_long == pytest.approx(0.2578, abs=1e-4) and h_long > h_hoap2 + 0.02
    assert long_leg.footstep_region().x[1] > hoap2.footstep_region().x[1]
