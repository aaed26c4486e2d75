"""Disturbances the plan does not know: terrain errors (:mod:`zmpbench.terrain.mismatch`) and a
payload on the simulated body (:mod:`zmpbench.sim.payload`)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.plan import FootstepPlan
from zmpbench.robots import get_robot
from zmpbench.sim.mujoco_world import MuJoCoWorld
from zmpbench.sim.payload import combined_inertial, payload_urdf, simulated_robot
from zmpbench.sim.pybullet_world import PyBulletWorld
from zmpbench.sim.settings import WalkSettings
from zmpbench.terrain import TerrainError, get_terrain
from zmpbench.terrain.mismatch import mismatched_terrain


# -- terrain ---------------------------------------------------------------------------------
@pytest.mark.parametrize(("step", "slope"), [(0.01, 0.0), (-0.015, 0.0), (0.0, 5.0), (0.01, -3.0)])
def test_flat_ground_gets_the_stated_step_and_slope_beyond_x0_only(step, slope):
    """Before x0 the simulated surface is the plan's (z = 0); beyond it, step + (x - x0)
    tan(slope), to 1e-12 m, and its normal is tilted by the slope."""
    x0 = 0.3
    t = mismatched_terrain(None, step, slope, x0)
    xs = np.array([-1.0, 0.0, 0.29, 0.31, 0.5, 1.2])
    ys = np.array([0.0, 0.05, -0.1, 0.0, 0.1, -0.05])
    want = np.where(xs < x0, 0.0, step + (xs - x0) * math.tan(math.radians(slope)))
    np.testing.assert_allclose(t.height(xs, ys), want, rtol=0, atol=1e-12)
    n = t.normal(1.0, 0.0)
    assert math.degrees(math.atan2(-n[0], n[2])) == pytest.approx(slope, abs=1e-9)


def test_stairs_beyond_x0_are_each_raised_by_the_step_error():
    """x0 before the first riser: every point of the stairs is 5 mm higher (1e-12 m), the
    ground before x0 unchanged; the planned terrain is not modified."""
    s = get_terrain("stairs_up")
    t = mismatched_terrain(s, 0.005, 0.0, 0.2)
    xs = np.linspace(-0.5, 2.5, 61) + 0.013  # no point on the line x0 itself
    diff = t.height(xs, 0.0) - s.height(xs, 0.0)
    np.testing.assert_allclose(diff, np.where(xs < 0.2, 0.0, 0.005), rtol=0, atol=1e-12)
    assert t.params["step_error_m"] == 0.005 and "step_error_m" not in s.params


def test_no_error_returns_the_terrain_itself_and_a_straddled_block_is_refused():
    s = get_terrain("stairs_up")
    assert mismatched_terrain(s, 0.0, 0.0, 0.5) is s
    assert mismatched_terrain(None, 0.0, 0.0, 0.5) is None
    with pytest.raises(TerrainError, match="disturbances.terrain_error_x_m"):
        mismatched_terrain(s, 0.01, 0.0, 0.5)  # inside the first tread's block


# -- payload ---------------------------------------------------------------------------------
def test_combined_inertial_is_the_sum_of_the_parts_about_any_point():
    """Mass adds; the CoM is the weighted mean; the inertia about the origin of the combined
    body equals the body's plus the point mass's, each moved there by the parallel-axis theorem."""
    rng = np.random.default_rng(3)
    a = rng.normal(size=(3, 3))
    i0 = a @ a.T + np.eye(3)
    c0, p, m0, mp = rng.normal(size=3), rng.normal(size=3), 1.7, 0.4
    total, c, inertia = combined_inertial(m0, c0, i0, mp, p)

    def about_origin(m, d, i):
        return i + m * (d @ d * np.eye(3) - np.outer(d, d))

    assert total == pytest.approx(m0 + mp, abs=1e-15)
    np.testing.assert_allclose(c, (m0 * c0 + mp * p) / (m0 + mp), atol=1e-15)
    want = about_origin(m0, c0, i0) + about_origin(mp, p, np.zeros((3, 3)))
    np.testing.assert_allclose(about_origin(total, c, inertia), want, atol=1e-12)


@pytest.mark.parametrize("engine", [PyBulletWorld, MuJoCoWorld])
def test_the_simulated_body_carries_the_stated_payload(engine):
    """Round trip through the engine: with 0.8 kg at (0.02, -0.03, 0.1) m in the torso frame, the
    simulated total mass is the robot's + 0.8 kg (1e-9 kg) and the measured CoM of a standing
    pose is (M c + m p) / (M + m), p the payload's world position from the robot's FK (1e-7 m);
    the controller's robot keeps its own mass."""
    robot = get_robot("hoap2")
    mp, off = 0.8, np.array([0.02, -0.03, 0.1])
    dist = (
        WalkSettings()
        .replace({"disturbances.payload_kg": mp, "disturbances.payload_offset_m": tuple(off)})
        .disturbances
    )
    pose = robot.standing_pose()
    with simulated_robot(robot, dist) as heavy:
        assert heavy.urdf_path != robot.urdf_path
        with engine(robot) as plain, engine(heavy) as w:
            base = plain.reset_pose(pose, base_pose=(0.1, 0.0, 0.3))
            w.reset_pose(pose, base_pose=(0.1, 0.0, 0.3))
            c0, c1 = plain.read().com, w.read().com
        path = heavy.urdf_path
    assert not os.path.exists(path)  # the payload's URDF is removed after the walk
    big_m = robot.total_mass
    assert w.total_mass == pytest.approx(big_m + mp, abs=1e-9)
    assert robot.total_mass == pytest.approx(big_m)
    torso = robot.link_poses(pose, base)["TORSO"]
    p = torso[:3, :3] @ off + torso[:3, 3]
    np.testing.assert_allclose(c1, (big_m * c0 + mp * p) / (big_m + mp), atol=1e-7)


def test_a_payload_on_an_unknown_link_is_refused_naming_the_links():
    with pytest.raises(ParameterError, match="disturbances.payload_link.*TORSO"):
        payload_urdf(get_robot().urdf_path, "BACKPACK", 1.0, (0.0, 0.0, 0.0))


@pytest.mark.slow
def test_a_walk_lands_on_the_unplanned_step_and_records_the_errors():
    """Flat plan, the simulated ground 3 mm higher from x = 0.05 m (MuJoCo): the feet stand on it
    at the end (sole heights 3 mm, within 0.5 mm), the settings record the step and the payload.
    (An unplanned 5 mm or 1 cm step makes this open-loop walk fall on both engines.)"""
    from zmpbench.sim import simulate_walk

    plan = FootstepPlan.straight_walk(3, 0.1, 0.078, 1.2, dsp_duration=0.25,
                                      initial_rest=0.5, final_rest=0.5)  # fmt: skip
    s = WalkSettings().replace({
        "engine": "mujoco", "disturbances.terrain_step_m": 0.003,
        "disturbances.terrain_error_x_m": 0.05, "disturbances.payload_kg": 0.2,
    })  # fmt: skip
    res = simulate_walk(plan, "preview_control", settings=s)
    assert res.settings.disturbances.terrain_step_m == 0.003
    assert res.settings.disturbances.payload_kg == 0.2
    assert res.completed, res.fall_reason
    ref = simulate_walk(plan, "preview_control", settings=s.replace(
        {"disturbances.terrain_step_m": 0.0}))  # fmt: skip
    lift = res.sole_positions[-1, :, 2] - ref.sole_positions[-1, :, 2]
    np.testing.assert_allclose(lift, 0.003, atol=5e-4)
