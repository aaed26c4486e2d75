"""The MuJoCo engine (:class:`~zmpbench.sim.mujoco_world.MuJoCoWorld`): the same robot as the
model and PyBullet, the contact mapping in N/m, servos on every joint, falls, pushes and
determinism."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots import get_robot, list_robots
from zmpbench.sim.engines import make_world
from zmpbench.sim.mujoco_model import SOFT_IMPEDANCE
from zmpbench.sim.mujoco_world import MuJoCoWorld
from zmpbench.sim.pybullet_world import PyBulletWorld
from zmpbench.sim.settings import (
    WEBOTS_CONTACT_DAMPING,
    WEBOTS_CONTACT_STIFFNESS,
    WalkSettings,
)

G = 9.81


@pytest.mark.parametrize("name", list_robots())
def test_mass_and_com_of_a_pose_equal_the_model_and_pybullet(name):
    """Total mass = the model's (1e-12 kg); the CoM of a standing pose = the model's forward
    kinematics and PyBullet's (1e-9 m); sole frames = PyBullet's (1e-7 m)."""
    robot = get_robot(name)
    pose = robot.standing_pose()
    pose["rarm_shoulder_roll"] = -0.4  # an asymmetric pose
    pose["lleg_hip_yaw"] = 0.1
    with MuJoCoWorld(robot) as mw, PyBulletWorld(robot) as pw:
        base = mw.reset_pose(pose, base_pose=(0.1, -0.05, 0.3))
        pw.reset_pose(pose, base_pose=(0.1, -0.05, 0.3))
        m, p = mw.read(), pw.read()
    assert mw.total_mass == pytest.approx(robot.total_mass, abs=1e-12)
    np.testing.assert_allclose(m.com, robot.whole_body_com(pose, base), atol=1e-9)
    np.testing.assert_allclose(m.com, p.com, atol=1e-7)
    np.testing.assert_allclose(m.sole_positions, p.sole_positions, atol=1e-7)
    np.testing.assert_allclose(m.pad_positions, p.pad_positions, atol=1e-7)
    np.testing.assert_allclose(m.base_position, p.base_position, atol=1e-7)


def _standing(world: MuJoCoWorld, steps: int = 2000):
    robot = world.robot_model
    world.reset_pose(robot.standing_pose())
    world.step(steps)
    return world.read()


@pytest.mark.parametrize("sole", ["pads", "box"])
@pytest.mark.parametrize("k", [WEBOTS_CONTACT_STIFFNESS, 2e5])
def test_static_sinkage_is_the_springs(sole, k):
    """Standing still, the mean penetration of the n contact points is m g / (n k) (0.5 %) for a
    spring k in N/m (MuJoCo's solref is per unit effective mass), and each contact's normal
    force is k times its own penetration: the mapping of ``mujoco_model.soft_solref``."""
    robot = get_robot("hoap2")
    with MuJoCoWorld(robot, sole=sole, stiffness=k, damping=WEBOTS_CONTACT_DAMPING) as w:
        m = _standing(w)
        d = w.data
        n = d.ncon
        pen = -d.contact.dist[:n]
        fn = d.efc_force[d.contact.efc_address[:n]]
    assert n == 8  # four pads or four box corners per foot
    assert m.pad_forces.sum() == pytest.approx(w.total_mass * G, rel=1e-6)
    assert pen.mean() == pytest.approx(w.total_mass * G / (n * k), rel=5e-3)
    np.testing.assert_allclose(fn, k * pen, rtol=5e-3)


def test_contact_time_constant_is_the_dampers():
    """While a dropped robot (2 mm) lands, every contact's reference acceleration is its spring
    times (r + (c/k) v): the spring-damper's time constant c / k, whatever the pad's mass."""
    robot = get_robot("hoap2")
    k, c = WEBOTS_CONTACT_STIFFNESS, 200.0
    with MuJoCoWorld(robot, stiffness=k, damping=c) as w:
        w.reset_pose(robot.standing_pose(), ground_height=-0.002)
        m, moving = w.model, 0
        for _ in range(60):
            w.step()
            d = w.data
            n = d.ncon
            rows = d.contact.efc_address[:n]
            pad = np.where(d.contact.geom[:n, 0] == 0, d.contact.geom[:n, 1], d.contact.geom[:n, 0])
            spring = -m.geom_solref[pad, 0] / SOFT_IMPEDANCE  # MuJoCo's K / d per unit mass
            pos, vel = d.efc_pos[rows], d.efc_vel[rows]
            moving += int((np.abs(vel) > 1e-3).sum())
            np.testing.assert_allclose(
                d.efc_aref[rows], -spring * (pos + (c / k) * vel), rtol=1e-9, atol=1e-12
            )
    assert moving > 20


def test_stiff_default_sinks_less_than_a_tenth_of_a_millimetre():
    """The stiff default contact: the soles sink < 0.1 mm standing (PyBullet's rigid pads:
    0.01 mm), and the pad forces carry the weight."""
    with MuJoCoWorld(get_robot("hoap2")) as w:
        m = _standing(w)
        pen = -w.data.contact.dist[: w.data.ncon]
    assert 0.0 < pen.mean() < 1e-4
    assert m.pad_forces.sum() == pytest.approx(w.total_mass * G, rel=1e-6)


def test_refsafe_is_on_unless_turned_off(monkeypatch):
    """MuJoCo's floor on a contact's time constant (2 steps) is on by default; with
    ``mujoco_model.REFSAFE`` off (the RTF benchmark's rows) the compiled model disables it, and the
    stiff contact's time constant is then what ``STIFF_TIME_STEPS`` asks, below 2 steps."""
    from zmpbench.sim import mujoco_model

    bit = int(mujoco.mjtDisableBit.mjDSBL_REFSAFE)
    with MuJoCoWorld(get_robot("hoap2"), timestep=0.00125) as w:
        assert not w.model.opt.disableflags & bit
    monkeypatch.setattr(mujoco_model, "REFSAFE", False)
    monkeypatch.setattr(mujoco_model, "STIFF_TIME_STEPS", 1.6)
    with MuJoCoWorld(get_robot("hoap2"), timestep=0.00125) as w:
        assert w.model.opt.disableflags & bit
        assert w.model.geom_solref[0, 0] == pytest.approx(0.002)  # 1.6 steps of 1.25 ms


@pytest.mark.parametrize("sole", ["pads", "box"])
def test_sensor_zmp_standing_is_the_com_projection(sole):
    """Standing still on flat ground, the four-sensor ZMP of both feet is the CoM's ground
    projection (0.2 mm), for the pads and for the box sole's split readings."""
    with MuJoCoWorld(get_robot("hoap2"), sole=sole) as w:
        m = _standing(w, 3000)
    zmp = m.pad_forces @ m.pad_positions[:, :2] / m.pad_forces.sum()
    np.testing.assert_allclose(zmp, m.com[:2], atol=2e-4)


def test_set_joint_targets_drives_the_arms_and_refuses_unknown_joints():
    """An arm and the neck follow whole-body targets (within 1 mrad after 0.3 s); the leg targets
    stay; an unknown joint is a KeyError."""
    robot = get_robot("hoap2")
    with MuJoCoWorld(robot) as w:
        w.reset_pose(robot.standing_pose())
        target = {"rarm_shoulder_pitch": 1.2, "larm_elbow": -0.8, "neck_pan": 0.3}
        w.set_joint_targets(target)
        w.step(300)
        m = w.read()
        for name, q in target.items():
            assert m.joint_angles[w.joint_names.index(name)] == pytest.approx(q, abs=1e-3)
        with pytest.raises(KeyError):
            w.set_joint_targets({"tail": 0.0})


def test_torque_and_velocity_limits_hold_on_a_large_step():
    """A 1.07 rad step of a shoulder: the velocity-level servo would reach the 5 rad/s limit in
    one step, far past the torque limit; the acceleration limit (what the torque limit can do in
    one step with the other joints held) spreads it over a few steps with the torque near, never
    past, the limit; the joint never moves faster than the velocity limit (2 %), and it gets
    there."""
    robot = get_robot("hoap2")
    with MuJoCoWorld(robot) as w:
        w.reset_pose(robot.standing_pose())
        j = w.joint_names.index("rarm_shoulder_pitch")
        w.set_joint_targets({"rarm_shoulder_pitch": 0.5})
        taus, speeds = [], []
        for _ in range(600):
            w.step()
            m = w.read()
            taus.append(abs(m.joint_torques[j]))
            speeds.append(abs(m.joint_velocities[j]))
        assert m.joint_angles[j] == pytest.approx(0.5, abs=2e-3)
    taus, speeds = np.array(taus), np.array(speeds)
    assert taus.max() <= robot.max_torque + 1e-9
    assert taus.max() > 0.75 * robot.max_torque  # the acceleration limit is what bounds it
    assert np.argmax(speeds > 0.9 * robot.max_velocity) >= 3  # not in one step
    assert speeds.max() <= 1.02 * robot.max_velocity
    assert speeds.max() > 0.9 * robot.max_velocity


def test_a_hard_push_is_a_fall_on_a_non_foot_link():
    """A 60 N shove for 0.2 s topples the standing robot: a link other than the feet touches the
    ground and is named; a gentle push does not."""
    robot = get_robot("hoap2")
    with MuJoCoWorld(robot) as w:
        w.reset_pose(robot.standing_pose())
        x0 = w.read().com[0]
        for _ in range(100):
            w.apply_push((3.0, 0.0, 0.0))
            w.step()
        w.step(500)
        m = w.read()
        assert m.illegal_contact is None and m.com[0] > x0
        feet = {n for s in ("L", "R") for n in robot.foot_links(s)}
        for k in range(3000):
            if k < 200:
                w.apply_push((0.0, 60.0, 0.0))
            w.step()
            if w.read().illegal_contact is not None:
                break
        assert w.read().illegal_contact not in feet | {None}


def test_pad_readings_and_illegal_contacts_are_the_contact_rows():
    """The pads' touch sensors and the feet's contact counts (read in C) give, at every step of
    a shove that rocks the robot onto its edge and topples it, what a scan of the contacts
    gives: each pad's summed normal force (``mj_contactForce``) bit for bit, and the first
    contact of a link that is not a foot's."""
    robot = get_robot("hoap2")
    feet = {n for s in ("L", "R") for n in robot.foot_links(s)}
    with MuJoCoWorld(robot) as w:
        w.reset_pose(robot.standing_pose())
        m_, d = w.model, w.data
        pad_of = {int(b): k for k, b in enumerate(w._pad_bodies)}
        lifted = named = 0
        f6 = np.zeros(6)
        for k in range(3000):
            if k < 200:
                w.apply_push((0.0, 60.0, 0.0))
            w.step()
            pads, illegal = np.zeros(len(pad_of)), None
            for i in range(d.ncon):
                mujoco.mj_contactForce(m_, d, i, f6)
                body = int(max(m_.geom_bodyid[g] for g in d.contact.geom[i]))
                if body in pad_of:
                    pads[pad_of[body]] += f6[0]
                if illegal is None and m_.body(body).name not in feet:
                    illegal = m_.body(body).name
            m = w.read()
            np.testing.assert_array_equal(m.pad_forces, pads)
            assert m.illegal_contact == illegal
            lifted += int((pads == 0.0).any() and pads.any())
            if illegal is not None:
                named += 1
                break
    assert lifted > 50 and named == 1  # the shove lifted pads, and a link hit the ground


def test_runs_are_deterministic():
    """Two worlds given the same calls give identical measurements."""
    robot = get_robot("hoap2")
    out = []
    for _ in range(2):
        with MuJoCoWorld(robot, sole="box", stiffness=2e4, damping=500.0) as w:
            w.reset_pose(robot.standing_pose())
            rows = []
            for k in range(300):
                if 100 <= k < 150:
                    w.apply_push((5.0, 5.0, 0.0))
                w.step()
                m = w.read()
                rows.append(np.concatenate([m.pad_forces, m.com, m.joint_angles, m.joint_torques]))
            out.append(np.array(rows))
    assert np.array_equal(out[0], out[1])


def test_make_world_builds_mujoco_from_the_settings():
    """``engine = "mujoco"`` gives a MuJoCoWorld with the settings' step, sole and contact."""
    s = WalkSettings().replace(
        {"engine": "mujoco", "timing.physics_dt": 0.002, "timing.ik_dt": 0.004, "contact.sole": "box",
         "contact.stiffness": 2e4, "contact.damping": 500.0, "servo.model": "webots"}
    )  # fmt: skip
    with make_world(s, get_robot("hoap2")) as w:
        assert isinstance(w, MuJoCoWorld)
        assert w.model.opt.timestep == 0.002 and w.sole == "box" and w.servo_model == "webots"
        solimp = w.model.geom_solimp[w.model.geom("RLEGEE_box").id]
        assert solimp[0] == solimp[1] == SOFT_IMPEDANCE
        assert w.model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"sole": "spheres"}, "sole"),
        ({"servo_model": "soft"}, "servo_model"),
        ({"stiffness": 1e4}, "stiffness"),
        ({"stiffness": -1.0, "damping": 1.0}, "stiffness"),
        ({"timestep": 0.0}, "timestep"),
        ({"lateral_friction": 0.0}, "lateral_friction"),
    ],
)
def test_bad_arguments_are_named(kw, name):
    with pytest.raises(ParameterError) as err:
        MuJoCoWorld(get_robot("hoap2"), **kw)
    assert err.value.name == name
