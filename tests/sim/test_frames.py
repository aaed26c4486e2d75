"""The W, F and T frames (seed paper, Sec. III) and planning a step in T."""

from __future__ import annotations

import math

import numpy as np
import pytest

import zmpbench
from zmpbench import LIPM, Footstep, FootstepPlan, ValidationError, zmp_reference
from zmpbench.frames import Frame, foot_frame, matrix_rpy, rpy_matrix, trajectory_frame
from zmpbench.sim.controller import reference_in_frame, trajectory_to_world


def _random_frame(rng: np.random.Generator) -> Frame:
    a = rng.normal(size=3)
    r = rpy_matrix(*a)
    return Frame(r, rng.normal(size=3))


def test_round_trip_points_and_trajectories():
    """from_world(to_world(p)) = p for points and (n, 3) trajectories, and inverse() agrees."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        f = _random_frame(rng)
        pts = rng.normal(size=(50, 3))
        np.testing.assert_allclose(f.from_world(f.to_world(pts)), pts, atol=1e-12)
        np.testing.assert_allclose(f.inverse().to_world(pts), f.from_world(pts), atol=1e-12)
        np.testing.assert_allclose(f.compose(f.inverse()).matrix, np.eye(4), atol=1e-12)
        one = pts[0]
        assert f.to_world(one).shape == (3,)


def test_distances_preserved():
    """A rigid frame keeps distances between points."""
    rng = np.random.default_rng(2)
    f = _random_frame(rng)
    a, b = rng.normal(size=3), rng.normal(size=3)
    assert np.linalg.norm(f.to_world(a) - f.to_world(b)) == pytest.approx(np.linalg.norm(a - b))


def test_rpy_round_trip():
    """matrix_rpy inverts rpy_matrix for |pitch| < pi/2."""
    for rpy in [(0.1, -0.2, 0.3), (-0.5, 0.4, -2.9), (0.0, 0.0, 0.0)]:
        assert matrix_rpy(rpy_matrix(*rpy)) == pytest.approx(rpy, abs=1e-12)


def test_trajectory_frame_is_gravity_aligned_with_foot_heading():
    """T: z = world z whatever the tilt; x = the foot's x axis projected on the horizontal plane."""
    st = Footstep("left", (0.3, 0.1, 0.05), yaw=0.4, roll=0.1, pitch=-0.2)
    t, f = trajectory_frame(st), foot_frame(st)
    np.testing.assert_allclose(t.rotation[:, 2], (0, 0, 1), atol=1e-15)
    fwd = f.rotation[:, 0].copy()
    fwd[2] = 0.0
    np.testing.assert_allclose(t.rotation[:, 0], fwd / np.linalg.norm(fwd), atol=1e-12)
    np.testing.assert_allclose(t.origin, st.position)
    assert t.yaw == pytest.approx(0.4)
    # F tilts: its z axis is the sole normal, not vertical
    assert f.rotation[2, 2] == pytest.approx(math.cos(0.1) * math.cos(0.2))


def test_bad_rotation_rejected():
    """A non-orthonormal rotation raises a ValidationError naming it."""
    with pytest.raises(ValidationError, match="Frame.rotation"):
        Frame(np.diag([1.0, 2.0, 1.0]), np.zeros(3))
    with pytest.raises(ValidationError, match="points"):
        Frame.identity().to_world(np.zeros((3, 2)))


@pytest.mark.parametrize("name", zmpbench.list_generators())
def test_planning_in_T_equals_planning_in_world(name):
    """Flat ground: the CoM planned in a step's T frame and placed through T is the world plan."""
    plan = FootstepPlan.straight_walk(2, 0.1, 0.078, 1.5).with_dsp_from_jerk_bound(20, 0.2, 0.24)
    ref = zmp_reference(plan, 0.05)
    model = LIPM(0.24)
    gen = zmpbench.get_generator(name)
    world = gen.generate(ref, model)
    step = plan.footsteps[2]
    turned = Footstep(step.foot, step.position, yaw=0.7)  # a T with a heading, to test rotations
    for frame in (trajectory_frame(step), trajectory_frame(turned)):
        local = gen.generate(reference_in_frame(ref, frame), model)
        placed = trajectory_to_world(local, frame, ref)
        np.testing.assert_allclose(placed.com, world.com, atol=1e-6)
        np.testing.assert_allclose(placed.zmp, world.zmp, atol=1e-6)
        np.testing.assert_allclose(placed.com_jerk, world.com_jerk, atol=1e-4)
