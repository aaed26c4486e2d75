"""The three frames of the seed paper's walking controller: world W, foot F and trajectory T.

Seed paper, Sec. III (Fig. 5): each step is planned in its own *trajectory frame* T, whose origin
is the support foot and whose z axis points against gravity; the CoM and swing-foot trajectories of
the step are computed in T and placed in the world through T. The *foot frame* F is attached to the
sole and tilts with the terrain under it.

Conventions (all frames right-handed, metres and radians):

* W: x forward, y left, z up (against gravity).
* F (:func:`foot_frame`): origin at the sole centre (``Footstep.position``), rotation
  ``Rz(yaw) Ry(pitch) Rx(roll)`` (the footstep's yaw, then the terrain's pitch and roll).
* T (:func:`trajectory_frame`): origin at the sole centre, z = W's z, x = the foot's forward axis
  projected on the horizontal plane (the choice the paper leaves open; see the notes). For the
  rotation above that projection has heading ``yaw`` whatever the pitch and roll, so
  ``T = (Rz(yaw), position)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from zmpbench.errors import ValidationError
from zmpbench.plan import Footstep


def rot_x(a: float) -> np.ndarray:
    """Rotation matrix about x by ``a`` [rad]."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Rotation matrix about y by ``a`` [rad]."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Rotation matrix about z by ``a`` [rad]."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)``: the orientation of a foot on tilted ground."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def matrix_rpy(r: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_matrix`: (roll, pitch, yaw) [rad], pitch in [-pi/2, pi/2]."""
    r = np.asarray(r, dtype=float)
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


@dataclass(frozen=True)
class Frame:
    """A rigid frame in the world: ``p_world = rotation @ p_local + origin``.

    Attributes:
        rotation: 3x3 rotation matrix, columns are the frame's axes in world coordinates.
        origin: the frame's origin in the world [m], shape (3,).
        name: a label (``"W"``, ``"T3"``...), for messages only.
    """

    rotation: np.ndarray
    origin: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        r = np.array(self.rotation, dtype=float)
        o = np.array(self.origin, dtype=float).reshape(-1)
        if r.shape != (3, 3) or not np.all(np.isfinite(r)):
            raise ValidationError(
                "Frame.rotation", f"array of shape {r.shape}", "a finite 3x3 matrix"
            )
        if not np.allclose(r.T @ r, np.eye(3), atol=1e-9) or np.linalg.det(r) <= 0.0:
            raise ValidationError(
                "Frame.rotation", r.tolist(), "a proper rotation (R^T R = I, det 1)"
            )
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise ValidationError("Frame.origin", o.tolist(), "3 finite numbers [m]")
        r.setflags(write=False)
        o.setflags(write=False)
        object.__setattr__(self, "rotation", r)
        object.__setattr__(self, "origin", o)

    @classmethod
    def identity(cls, name: str = "W") -> Frame:
        """The world frame itself."""
        return cls(np.eye(3), np.zeros(3), name)

    @classmethod
    def from_matrix(cls, m: np.ndarray, name: str = "") -> Frame:
        """From a 4x4 homogeneous transform."""
        m = np.asarray(m, dtype=float)
        if m.shape != (4, 4):
            raise ValidationError("Frame matrix", f"array of shape {m.shape}", "a 4x4 matrix")
        return cls(m[:3, :3], m[:3, 3], name)

    @property
    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous transform local -> world."""
        m = np.eye(4)
        m[:3, :3] = self.rotation
        m[:3, 3] = self.origin
        return m

    @property
    def yaw(self) -> float:
        """Heading of the frame's x axis in the horizontal plane [rad]."""
        return math.atan2(self.rotation[1, 0], self.rotation[0, 0])

    def inverse(self) -> Frame:
        """The world seen from this frame."""
        rt = self.rotation.T
        return Frame(rt, -rt @ self.origin, f"inv({self.name})")

    def compose(self, other: Frame) -> Frame:
        """``self * other``: ``other`` is given in this frame; the result is in the world."""
        return Frame(self.rotation @ other.rotation, self.to_world(other.origin), other.name)

    def to_world(self, points: np.ndarray) -> np.ndarray:
        """Points given in this frame, (3,) or (n, 3) [m] -> world coordinates, same shape."""
        p = _points(points)
        return p @ self.rotation.T + self.origin

    def from_world(self, points: np.ndarray) -> np.ndarray:
        """World points (3,) or (n, 3) [m] -> coordinates in this frame, same shape."""
        p = _points(points)
        return (p - self.origin) @ self.rotation

    def vectors_to_world(self, vectors: np.ndarray) -> np.ndarray:
        """Free vectors (velocities, accelerations...) (3,) or (n, 3) -> world; no translation."""
        return _points(vectors) @ self.rotation.T

    def vectors_from_world(self, vectors: np.ndarray) -> np.ndarray:
        """World free vectors (3,) or (n, 3) -> this frame; no translation."""
        return _points(vectors) @ self.rotation

    def rotation_to_world(self, r_local: np.ndarray) -> np.ndarray:
        """An orientation given in this frame -> world orientation."""
        return self.rotation @ np.asarray(r_local, dtype=float)

    def rotation_from_world(self, r_world: np.ndarray) -> np.ndarray:
        """A world orientation -> orientation in this frame."""
        return self.rotation.T @ np.asarray(r_world, dtype=float)

    # planar helpers (the generators work in xy of a gravity-aligned frame)
    def xy_to_world(self, xy: np.ndarray, z: float | np.ndarray = 0.0) -> np.ndarray:
        """Planar points (n, 2) of this frame at height ``z`` -> world xy (n, 2) [m]."""
        p = np.atleast_2d(np.asarray(xy, dtype=float))
        full = np.column_stack([p, np.broadcast_to(z, (p.shape[0],))])
        return self.to_world(full)[:, :2]

    def xy_from_world(self, xy: np.ndarray, z: float | np.ndarray = 0.0) -> np.ndarray:
        """World planar points (n, 2) at height ``z`` -> this frame's xy (n, 2) [m]."""
        p = np.atleast_2d(np.asarray(xy, dtype=float))
        full = np.column_stack([p, np.broadcast_to(z, (p.shape[0],))])
        return self.from_world(full)[:, :2]

    @property
    def is_gravity_aligned(self) -> bool:
        """Whether the frame's z axis is the world's (within 1e-12)."""
        return bool(np.allclose(self.rotation[:, 2], (0.0, 0.0, 1.0), atol=1e-12))


def _points(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.shape[-1:] != (3,) or p.ndim > 2:
        raise ValidationError("points", f"array of shape {p.shape}", "shape (3,) or (n, 3)")
    return p


def foot_frame(footstep: Footstep) -> Frame:
    """F: the sole frame of a footstep, tilted with the terrain (module docstring) [m, rad]."""
    r = rpy_matrix(footstep.roll, footstep.pitch, footstep.yaw)
    return Frame(r, np.asarray(footstep.position), f"F({footstep.foot})")


def trajectory_frame(footstep: Footstep) -> Frame:
    """T: origin at the support foot's sole centre, z against gravity, x the foot's heading.

    Seed paper, Sec. III: the frame each step's CoM and swing trajectories are planned in. The
    x axis is the foot's forward axis projected on the horizontal plane; for
    ``Rz(yaw) Ry(pitch) Rx(roll)`` that is the heading ``yaw``.
    """
    f = foot_frame(footstep)
    fwd = f.rotation[:, 0]
    heading = math.atan2(fwd[1], fwd[0])
    if math.hypot(fwd[0], fwd[1]) < 1e-9:
        raise ValidationError(
            "footstep.pitch", footstep.pitch, "|pitch| < pi/2", "the foot's x axis is vertical"
        )
    return Frame(rot_z(heading), np.asarray(footstep.position), f"T({footstep.foot})")
