"""The walking controller on the PyBullet HOAP-2: walks, determinism, falls, IK failures."""

from __future__ import annotations

import numpy as np
import pytest

import zmpbench
from zmpbench import FootstepPlan
from zmpbench.robots import get_robot
from zmpbench.robots.hoap2 import sensors
from zmpbench.robots.hoap2.world import HoapWorld
from zmpbench.sim import Push, paper_plan, simulate_walk
from zmpbench.sim.controller import WalkingController, walking_com_height
from zmpbench.sim.pybullet_world import PyBulletWorld

H = walking_com_height()[0]


def short_plan(n_steps: int = 2, step_length: float = 0.1) -> FootstepPlan:
    """The paper's step (0.1 m, 1.5 s, DSP from the jerk bound), ``n_steps`` of them."""
    base = FootstepPlan.straight_walk(
        n_steps, step_length, 0.078, 1.5, initial_rest=0.5, final_rest=0.5
    )
    return base.with_dsp_from_jerk_bound(20, 0.2, H)


def test_walking_com_height_matches_pybullet():
    """H from the kinematic model equals the CoM height PyBullet reports for the same pose (1 mm)."""
    ctrl = WalkingController(short_plan(1), "convolution_sum")
    with HoapWorld() as w:
        w.reset_pose(ctrl.initial_joint_angles(), base_pose=ctrl.initial_base())
        com = w.com()
    assert com[2] == pytest.approx(ctrl.com_height, abs=1e-3)
    # the CoM starts over the stance midpoint, where the reference starts, up to the fixed
    # CoM-pelvis offset's error (the legs re-solved by IK move the CoM in the pelvis frame)
    np.testing.assert_allclose(com[:2], ctrl.reference.zmp[0], atol=2.5e-3)


def test_world_read_matches_the_model_sensors():
    """The engine world's one-call measurement equals the sensor module's pad forces, ZMP and the
    world's CoM, on the same standing robot after 200 steps."""
    ctrl = WalkingController(short_plan(1), "convolution_sum")
    with HoapWorld(position_gain=0.2) as w, PyBulletWorld(get_robot(), position_gain=0.2) as pw:
        for world in (w, pw):
            world.reset_pose(ctrl.initial_joint_angles(), base_pose=ctrl.initial_base())
            world.step(200)
        m = pw.read()
        reading = sensors.sensor_zmp(w)
        forces, pad_pos = m.pad_forces, m.pad_positions
        np.testing.assert_allclose(
            forces, np.concatenate([reading.forces["L"], reading.forces["R"]]), atol=1e-9
        )
        np.testing.assert_allclose(forces @ pad_pos[:, :2] / forces.sum(), reading.both, atol=1e-8)
        np.testing.assert_allclose(m.com, w.com(), atol=1e-8)


def test_ik_knots_match_per_step_ik():
    """Joint targets splined through 5 ms IK knots equal per-step IK to 1e-5 rad (~2 um at the foot).

    The largest difference is at lift-off, where the raised cosine's acceleration steps.
    """
    plan = short_plan(1)
    coarse = WalkingController(plan, "convolution_sum", ik_dt=0.005, physics_dt=0.001)
    fine = WalkingController(plan, "convolution_sum", ik_dt=0.001, physics_dt=0.001)
    t = fine.knot_times[fine.knot_times <= coarse.end_time]
    q, _ = coarse.leg_targets(t)
    assert np.abs(q - fine.knot_q[: t.size]).max() < 1e-5


def test_unreachable_plan_is_reported_not_raised():
    """A 0.4 m step is out of the leg's reach: the walk stops at the IK failure and says when."""
    res = simulate_walk(short_plan(1, step_length=0.4), "convolution_sum", max_time=None)
    assert not res.completed and not res.fell
    assert res.fall_reason.startswith("ik:") and "unreachable" in res.fall_reason
    assert 0.0 < res.time_of_fall < res.plan.duration
    assert res.times[-1] <= res.time_of_fall + 1e-9


def test_controller_options_reach_the_controller_and_unknown_ones_are_refused():
    """``controller_options`` set walk settings by their flat names (recorded in the settings);
    an unknown name, or a value out of range, raises naming it."""
    res = simulate_walk(
        short_plan(1), "convolution_sum", max_time=0.05,
        controller_options={"heel_off_share": 0.05, "swing_toe_pitch_deg": 20.0},
    )  # fmt: skip
    assert res.settings["heel_off_share"] == 0.05
    assert res.settings["swing_toe_pitch_deg"] == pytest.approx(20.0)
    assert res.settings.swing.heel_off_share == 0.05
    with pytest.raises(zmpbench.ParameterError, match=r"controller_options\['heel_of_share'\]"):
        simulate_walk(short_plan(1), "convolution_sum", controller_options={"heel_of_share": 0.1})
    # a setting out of range names the flat name the caller used and the setting's path
    with pytest.raises(zmpbench.ParameterError, match=r"physics_dt = 0\.02 .*timing\.physics_dt"):
        simulate_walk(short_plan(1), "convolution_sum", controller_options={"physics_dt": 0.02})


def test_determinism():
    """Same plan, parameters and seed: identical arrays on two runs (sensor noise on)."""
    kw = dict(max_time=0.8, sensor_noise_n=0.05, seed=3)
    a = simulate_walk(short_plan(1), "convolution_sum", **kw)
    b = simulate_walk(short_plan(1), "convolution_sum", **kw)
    for name in ("zmp", "com", "joint_angles", "joint_torques", "contact", "pad_forces"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name


@pytest.mark.slow
def test_push_makes_a_fall_that_is_reported():
    """A 30 N sideways shove for 0.3 s topples the robot: fell, with a time after the push."""
    res = simulate_walk(short_plan(2), "convolution_sum", pushes=[Push(0.6, 0.3, (0.0, 30.0, 0.0))])
    assert res.fell and not res.completed
    assert 0.6 < res.time_of_fall < res.plan.duration
    assert res.fall_reason
    assert res.times[-1] == pytest.approx(res.time_of_fall)
    assert res.steps_completed < res.plan.n_swings


@pytest.mark.slow
@pytest.mark.parametrize("name", zmpbench.list_generators())
def test_short_walk_completes(name):
    """Two paper steps and a closing step with each generator: no fall, the plan's distance
    walked (0.2 m; for a generator that chooses footsteps, its own footsteps'), CoM tracked."""
    res = simulate_walk(short_plan(2), name)
    assert not res.fell, res.fall_reason
    assert res.completed and res.steps_completed == res.plan.n_swings == 3
    pts = res.plan.support_points()  # the walk's plan: the chosen footsteps, if chosen
    planned = float(np.linalg.norm(pts[-1] - pts[0]))
    if not zmpbench.generator_class(name).capabilities.chooses_footsteps:
        assert planned == pytest.approx(0.2)
    assert res.distance_m == pytest.approx(planned, abs=0.01)
    assert np.abs(res.com[:, :2] - res.com_target[:, :2]).max() < 0.015


def test_paper_plan_uses_the_robot_height():
    """The paper's walk at this robot's H: DSP = 0.1 m / (H/g * 20 - 0.2) (Eqs. 9-12)."""
    plan = paper_plan()
    v = H / zmpbench.GRAVITY * 20.0 - 0.2
    assert plan.dsp_durations[1] == pytest.approx(0.1 / v)
    assert plan.n_swings == 11
    assert plan.step_durations() == pytest.approx(np.full(11, 1.5))
