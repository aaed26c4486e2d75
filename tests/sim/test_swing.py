"""Raised-cosine swing-foot interpolation (seed paper, Sec. III)."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench import ValidationError
from zmpbench.sim.swing import swing_angles, swing_positions, swing_velocities

P0 = np.array([0.0, -0.039, 0.0])
P1 = np.array([0.2, -0.039, 0.0])
H = 0.02


def test_starts_and_ends_at_the_given_poses_at_rest():
    """p(0) = start, p(1) = end, and the velocity is zero at both ends."""
    p = swing_positions(P0, P1, H, [0.0, 1.0])
    np.testing.assert_allclose(p, [P0, P1], atol=1e-15)
    v = swing_velocities(P0, P1, H, [0.0, 1.0], 1.2)
    np.testing.assert_allclose(v, 0.0, atol=1e-15)
    a = swing_angles([0.0, 0.05], [0.1, -0.05], [0.0, 1.0])
    np.testing.assert_allclose(a, [[0.0, 0.05], [0.1, -0.05]], atol=1e-15)


def test_peak_height_is_the_swing_height():
    """On flat ground the foot peaks at the swing height, at mid-swing."""
    u = np.linspace(0.0, 1.0, 20001)
    z = swing_positions(P0, P1, H, u)[:, 2]
    assert z.max() == pytest.approx(H, rel=1e-12)
    assert u[np.argmax(z)] == pytest.approx(0.5)
    assert z.min() >= -1e-15


def test_velocity_is_the_derivative_of_position():
    """swing_velocities matches central differences of swing_positions (D = 1.2 s)."""
    d = 1.2
    u = np.linspace(0.0, 1.0, 4001)
    p = swing_positions(P0, P1, H, u)
    v = swing_velocities(P0, P1, H, u, d)
    fd = np.gradient(p, u * d, axis=0)
    np.testing.assert_allclose(v[1:-1], fd[1:-1], atol=1e-5)


def test_phase_outside_range_rejected():
    """A phase outside [0, 1] raises, naming the value and the range."""
    with pytest.raises(ValidationError, match=r"u = 1\.5 .*\[0, 1\]"):
        swing_positions(P0, P1, H, [0.2, 1.5])
    with pytest.raises(ValidationError, match="swing_height"):
        swing_positions(P0, P1, -0.01, 0.5)


# -- swings up: early rise, toe-off pitch about the front pads ------------------------------------
def test_rise_end_finishes_the_vertical_travel_early_and_leaves_the_horizontal_alone():
    """With ``rise_end`` the foot is at the landing height (plus the bump) from ``rise_end`` on,
    leaves and lands at rest vertically, and travels horizontally as without it."""
    from zmpbench.sim.swing import clearance, terrain_swing_positions

    p0, p1 = np.array([0.0, -0.039, 0.0]), np.array([0.25, -0.039, 0.06])
    u = np.linspace(0.0, 1.0, 2001)
    plain = terrain_swing_positions(p0, p1, H, u, (0.1, 0.0))
    early = terrain_swing_positions(p0, p1, H, u, (0.1, 0.0), rise_end=0.45)
    np.testing.assert_allclose(early[:, :2], plain[:, :2], atol=1e-15)
    bump = H * clearance(u)[0]
    after = u >= 0.45
    np.testing.assert_allclose(early[after, 2] - bump[after], p1[2], atol=1e-15)
    before = (u > 0.0) & (u < 0.45)
    assert np.all(early[before, 2] - bump[before] < p1[2])
    assert np.all(early[before, 2] - bump[before] > p0[2])
    dz = np.gradient(early[:, 2] - bump, u)
    assert abs(dz[0]) < 1e-2 * np.max(np.abs(dz)) and abs(dz[-1]) < 1e-12
    with pytest.raises(ValidationError, match=r"rise_end = 0\.0 .*\(0, 1\]"):
        terrain_swing_positions(p0, p1, H, u, rise_end=0.0)


def test_toe_off_bump_is_a_c1_unit_bump_from_start_to_end():
    """0 outside [start, end], 1 at the peak, continuous with a continuous slope; bad phase
    orders are refused."""
    from zmpbench.sim.swing import toe_off_bump

    start, peak, end = -0.1, 0.28, 0.7
    u = np.linspace(-0.3, 1.0, 130001)
    b = toe_off_bump(u, start, peak, end)
    assert np.all(np.abs(b[(u <= start) | (u >= end)]) < 1e-30)
    assert toe_off_bump(peak, start, peak, end) == pytest.approx(1.0, abs=1e-15)
    assert np.all((b >= 0.0) & (b <= 1.0))
    db = np.diff(b) / np.diff(u)
    assert np.max(np.abs(np.diff(db))) < 1e-3  # no kink: the slope changes smoothly
    for bad in ((0.3, 0.28, 0.7), (-0.1, 0.8, 0.7)):
        with pytest.raises(ValidationError, match="start < peak < end"):
            toe_off_bump(u, *bad)


def test_pitch_about_keeps_the_pivot_and_pitches_toe_down():
    """The pivot point keeps its place, the rotation stays a rotation, and a positive angle puts
    the toe down (the sole's x axis gains a downward component)."""
    from zmpbench.sim.swing import pitch_about

    rng = np.random.default_rng(3)
    ang = rng.uniform(-0.5, 0.5, 3)
    from zmpbench.sim.controller import rpy_matrices

    rot = rpy_matrices(np.column_stack([rng.uniform(-0.3, 0.3, 3), ang, rng.uniform(-1, 1, 3)]))
    pos = rng.uniform(-1.0, 1.0, (3, 3))
    theta = np.array([0.0, 0.2, 0.45])
    new_pos, new_rot = pitch_about(pos, rot, theta, 0.04)
    e = np.array([0.04, 0.0, 0.0])
    np.testing.assert_allclose(new_pos + new_rot @ e, pos + rot @ e, atol=1e-15)
    for r in new_rot:
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-14)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(new_pos[0], pos[0], atol=1e-15)
    np.testing.assert_allclose(new_rot[0], rot[0], atol=1e-15)
    # toe-down: in the unpitched sole's frame, the new x axis points down by sin(theta)
    for k in (1, 2):
        local_x = rot[k].T @ new_rot[k][:, 0]
        assert local_x[2] == pytest.approx(-np.sin(theta[k]), abs=1e-14)
