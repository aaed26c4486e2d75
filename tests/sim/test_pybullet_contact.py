"""The PyBullet world's Webots-like options: box sole, compliant contact, Webots' motor."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots import get_robot
from zmpbench.sim.engine_defaults import PYBULLET_SEQUENTIAL_IMPULSE
from zmpbench.sim.engines import make_world
from zmpbench.sim.pybullet_sole import BULLET_DEFAULT_CONTACT_DAMPING, box_sole_of
from zmpbench.sim.pybullet_world import PyBulletWorld
from zmpbench.sim.settings import (
    WEBOTS_CONTACT_DAMPING,
    WEBOTS_CONTACT_STIFFNESS,
    WEBOTS_MOTOR_P,
    WalkSettings,
)

ROBOT = get_robot("hoap2")


def _world(**changes: object) -> PyBulletWorld:
    return make_world(WalkSettings().replace(changes), ROBOT)


def _contacts(w: PyBulletWorld) -> list:
    return [pt for g in w.ground_bodies for pt in w.client.getContactPoints(bodyA=w.body, bodyB=g)]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"sole": "spheres"}, "sole"),
        ({"servo_model": "pd"}, "servo_model"),
        ({"contact_stiffness": 2e4}, "contact_stiffness"),
        ({"contact_stiffness": -1.0, "contact_damping": 1.0}, "contact_stiffness"),
        ({"contact_stiffness": 2e4, "contact_damping": -1.0}, "contact_damping"),
    ],
)
def test_bad_world_options_are_typed_errors(kwargs: dict, name: str) -> None:
    with pytest.raises(ParameterError) as exc:
        PyBulletWorld(ROBOT, **kwargs)
    assert exc.value.name == name


def test_webots_sole_figures_are_the_protos() -> None:
    """Hoap2.proto: the TouchSensor's boundingObject Box 0.015 x 0.062 x 0.094 turned about y,
    at 0.0112 m ahead of the ankle."""
    assert box_sole_of(ROBOT) == (0.094, 0.062, 0.015, 0.0112)


def test_contact_parameters_reach_the_engine_with_bullets_combination() -> None:
    """The foot links carry k and c - 0.1 (the ground keeps Bullet's 0.1 N s/m); the pads, not
    touching the ground with a box sole, carry nothing."""
    with _world(**{"contact.sole": "box", "contact.stiffness": WEBOTS_CONTACT_STIFFNESS,
                   "contact.damping": WEBOTS_CONTACT_DAMPING, **PYBULLET_SEQUENTIAL_IMPULSE}) as w:  # fmt: skip
        for j in w.soles:
            info = w.client.getDynamicsInfo(w.body, j)
            assert info[9] == pytest.approx(WEBOTS_CONTACT_STIFFNESS)
            assert info[8] + BULLET_DEFAULT_CONTACT_DAMPING == pytest.approx(500.0)
        assert w.client.getDynamicsInfo(w.body, w.pads[0])[9] == -1.0


@pytest.mark.slow
def test_box_sole_readings_keep_the_contact_force_and_its_cop() -> None:
    """Standing, then leaning forward (ankles): per foot the four readings sum to the box's
    contact normal forces and their centre of pressure at the sensor points is the contacts'
    (negative readings included: the box's corners lie outside the sensor rectangle)."""
    with _world(**{"contact.sole": "box"}) as w:
        pose = ROBOT.standing_pose()
        w.reset_pose(pose)
        w.step(300)
        for lean in (0.0, -0.08):  # ankle pitch < 0: shanks forward, the load on the toes
            tgt = {n: v + (lean if "ankle_pitch" in n else 0.0) for n, v in pose.items()}
            w.set_joint_targets(tgt)
            w.step(200)
            m = w.read()
            pts = _contacts(w)
            assert pts and all(pt[3] in w.soles for pt in pts)  # the pads touch nothing
            for side, sole in enumerate(w.soles):  # left, then right
                mine = [pt for pt in pts if pt[3] == sole]
                f = np.array([pt[9] for pt in mine])
                cop = f @ np.array([pt[6] for pt in mine])[:, :2] / f.sum()
                r = m.pad_forces[4 * side : 4 * side + 4]
                pos = m.pad_positions[4 * side : 4 * side + 4, :2]
                assert r.sum() == pytest.approx(f.sum(), rel=1e-12)
                # the sensor points lie on the sole surface, the contacts 0.01-0.5 mm below it
                np.testing.assert_allclose(r @ pos / r.sum(), cop, atol=2e-5)
        assert np.argmax(m.pad_forces[:4]) in (0, 1)  # leaning forward loads the front sensors


@pytest.mark.slow
@pytest.mark.parametrize("sole", ["pads", "box"])
def test_static_sinkage_is_weight_over_contacts_times_stiffness(sole: str) -> None:
    """Standing still on n contact points of k = 20 kN/m each, the mean contact depth grows by
    m g / (n k) (0.44 mm for n = 8) over the rigid contact's (which leaves ~0.01 mm): Sum k d_i
    = m g whatever the load's distribution. 2 % covers the solver's convergence (the
    sequential-impulse solver at 1 ms: the direct one has no contact spring)."""
    depth = {}
    for contact in ("rigid", "webots"):
        k, c = (None, None) if contact == "rigid" else (2e4, 500.0)
        spring = {"contact.sole": sole, "contact.stiffness": k, "contact.damping": c}
        with _world(**spring, **PYBULLET_SEQUENTIAL_IMPULSE, **{"timing.physics_dt": 0.001}) as w:
            w.reset_pose(ROBOT.standing_pose())
            w.step(1500)
            pts = _contacts(w)
            depth[contact] = -np.mean([pt[8] for pt in pts])
            n, weight = len(pts), w.total_mass * 9.81
            assert sum(pt[9] for pt in pts) == pytest.approx(weight, rel=1e-3)
    expected = weight / (n * 2e4)
    assert n == 8
    assert depth["webots"] - depth["rigid"] == pytest.approx(expected, rel=0.02)


@pytest.mark.slow
def test_webots_servo_is_a_clipped_velocity_servo() -> None:
    """Webots' motor: velocity = P (target - q) clipped at 5 rad/s, torque at most 9 N m. A 1.5
    rad arm move runs at 5 rad/s, then at P times the error; the knees, asked to straighten
    under the load, saturate at 9 N m and never exceed it."""
    with PyBulletWorld(ROBOT, servo_model="webots") as w:
        pose = ROBOT.standing_pose()
        w.reset_pose(pose)
        w.step(300)
        names = list(w.joint_names)
        arm = names.index("rarm_shoulder_pitch")
        target = pose["rarm_shoulder_pitch"] - 1.5
        tgt = dict(pose, rarm_shoulder_pitch=target)
        tgt.update({n: 0.0 for n in names if n.endswith(("knee", "hip_pitch", "ankle_pitch"))})
        w.set_joint_targets(tgt)
        q_prev = w.read().joint_angles[arm]
        v, tau, law = [], [], []
        for _ in range(500):
            w.step()
            m = w.read()
            v.append(m.joint_velocities[arm])
            law.append(np.clip(WEBOTS_MOTOR_P * (target - q_prev), -5.0, 5.0))
            tau.append(np.abs(m.joint_torques).max())
            q_prev = m.joint_angles[arm]
        v, law, tau = np.array(v), np.array(law), np.array(tau)
    assert max(tau) == pytest.approx(9.0) and max(tau) <= 9.0 + 1e-9
    assert np.abs(v).max() <= 5.0 + 0.01 and np.abs(v).max() > 4.99
    free = np.arange(len(v)) > 20  # past the torque-limited start of the arm
    np.testing.assert_allclose(v[free], law[free], atol=0.02)
