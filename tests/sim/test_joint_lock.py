"""``servo.lock_upper_body``: the joints a walk never moves loaded as fixed joints, on every
engine."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots import get_robot
from zmpbench.sim import paper_plan, simulate_walk
from zmpbench.sim.engines import make_world
from zmpbench.sim.joint_lock import locked_urdf
from zmpbench.sim.mujoco_world import MuJoCoWorld
from zmpbench.sim.pybullet_world import PyBulletWorld
from zmpbench.sim.settings import ENGINES, WalkSettings
from zmpbench.sim.walk import PAPER_GENERATOR_DT_S

ROBOT = get_robot("hoap2")
LEGS = set(ROBOT.leg_joint_names("R") + ROBOT.leg_joint_names("L"))
UPPER = [n for n in ROBOT.joint_names if n not in LEGS]
WORLDS = {"pybullet": PyBulletWorld, "mujoco": MuJoCoWorld}


def _standing(lock: bool, engine: str):
    settings = WalkSettings().replace({"servo.lock_upper_body": lock, "engine": engine})
    world = make_world(settings, ROBOT)
    world.reset_pose(ROBOT.standing_pose())
    return world, world.read()


def test_every_engine_is_covered() -> None:
    assert sorted(WORLDS) == sorted(ENGINES)


@pytest.mark.parametrize("engine", ENGINES)
def test_locking_keeps_the_model_and_reports_the_locked_angles(engine: str) -> None:
    free, m_free = _standing(False, engine)
    locked, m_locked = _standing(True, engine)
    try:
        pose = ROBOT.standing_pose()
        # the standing pose bends the arms: the fixed joints' rotations are not the identity
        assert any(abs(pose[n]) > 0.1 for n in UPPER)
        assert sorted(locked.locked) == sorted(UPPER)
        assert locked.total_mass == pytest.approx(free.total_mass, abs=1e-9)
        np.testing.assert_allclose(m_locked.com, m_free.com, rtol=0, atol=1e-9)
        np.testing.assert_allclose(m_locked.pad_positions, m_free.pad_positions, atol=1e-9)
        idx = [ROBOT.joint_names.index(n) for n in UPPER]
        assert m_locked.joint_angles.shape == (len(ROBOT.joint_names),)
        np.testing.assert_array_equal(m_locked.joint_angles[idx], [pose[n] for n in UPPER])
        np.testing.assert_array_equal(m_locked.joint_velocities[idx], 0.0)
        np.testing.assert_array_equal(m_locked.joint_torques[idx], 0.0)
        legs = [ROBOT.joint_names.index(n) for n in sorted(LEGS)]
        np.testing.assert_allclose(
            m_locked.joint_angles[legs], m_free.joint_angles[legs], atol=1e-12
        )
    finally:
        free.close()
        locked.close()


@pytest.mark.parametrize("engine", ENGINES)
def test_a_locked_walk_holds_the_upper_body_at_its_angles(engine: str) -> None:
    settings = WalkSettings().replace(
        {"servo.lock_upper_body": True, "timing.max_time": 0.3, "engine": engine}
    )
    res = simulate_walk(
        paper_plan(), "convolution_sum", generator_dt=PAPER_GENERATOR_DT_S, settings=settings
    )
    pose = ROBOT.standing_pose()
    idx = [res.joint_names.index(n) for n in UPPER]
    assert res.joint_angles.shape[1] == len(ROBOT.joint_names) and not res.fell
    np.testing.assert_array_equal(res.joint_angles[:, idx], np.tile([pose[n] for n in UPPER],
                                                                   (len(res.times), 1)))  # fmt: skip


@pytest.mark.parametrize("value", ["yes", 1, None])
def test_lock_upper_body_must_be_a_bool(value: object) -> None:
    with pytest.raises(ParameterError, match="servo.lock_upper_body"):
        WalkSettings().replace({"servo.lock_upper_body": value})


@pytest.mark.parametrize(
    ("locked", "name"),
    [
        ({"no_such_joint": 0.0}, "locked_joints"),
        ({"neck_pan": math.nan}, "neck_pan"),
        ({"neck_pan": "up"}, "neck_pan"),
        ([("neck_pan", 0.0)], "locked_joints"),
    ],
)
@pytest.mark.parametrize("engine", ENGINES)
def test_bad_locked_joints_are_typed_errors(locked: object, name: str, engine: str) -> None:
    with pytest.raises(ParameterError, match=name):
        WORLDS[engine](ROBOT, locked_joints=locked)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_locked_joint_cannot_be_moved(engine: str) -> None:
    world = WORLDS[engine](ROBOT, locked_joints={"neck_pan": 0.0})
    try:
        with pytest.raises(ParameterError, match="neck_pan"):
            world.reset_pose({"neck_pan": 0.2})
        world.reset_pose({"neck_pan": 0.0})
        with pytest.raises(ParameterError, match="neck_pan"):
            world.set_joint_targets({"neck_pan": 0.1})
    finally:
        world.close()


def test_locked_urdf_refuses_a_joint_it_cannot_fix() -> None:
    with pytest.raises(ParameterError, match="locked joint"):
        locked_urdf(ROBOT.urdf_path, {"no_such_joint": 0.0})
