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
