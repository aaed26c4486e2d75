"""HOAP-2 leg forward kinematics, closed-form leg inverse kinematics and a model-side whole-body CoM.

The generic code of :mod:`zmpbench.robots.kinematics` bound to :data:`~zmpbench.robots.hoap2.params.HOAP2`
(:data:`LEGS`); the functions below are its methods, kept as module functions for their users.

Frames (see ``docs/hoap2_model.md``): poses are 4x4 homogeneous transforms in metres. The leg
chain from the pelvis (``ROOT``) is ``Tz(±0.039 y) Rz(hip_yaw) Rx(hip_roll) Ry(hip_pitch)
T(0,0,-0.1) Ry(knee) T(0,0,-0.1) Ry(ankle_pitch) Rx(ankle_roll) T(0,0,-0.037)``; the end frame is
the sole frame ``RLEGEE``/``LLEGEE``: on the sole surface (ground contact plane), directly under
the ankle axes, axes parallel to the foot. (The sole centre is 0.009 m ahead of it.)

Angles are radians, in the order hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll. Leg IK
never clips: a target that cannot be reached, or needs an angle outside the joint ranges of
:mod:`zmpbench.robots.hoap2.params`, raises :class:`UnreachableError` (defined, with
:class:`KinematicsError`, in :mod:`zmpbench.robots.base`; re-exported here).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from zmpbench.frames import rot_x, rot_y, rot_z
from zmpbench.robots.base import KinematicsError, Side, UnreachableError
from zmpbench.robots.hoap2.params import HOAP2
from zmpbench.robots.kinematics import (
    LIMIT_TOL_RAD,
    REACH_TOL,
    LegKinematics,
    decompose_zxy,
    leg_joint_names_for,
    normalize_side,
)

__all__ = [
    "LEGS",
    "LIMIT_TOL_RAD",
    "REACH_TOL",
    "KinematicsError",
    "Side",
    "UnreachableError",
    "decompose_zxy",
    "hip_position",
    "leg_fk",
    "leg_ik",
    "leg_joint_names_for",
    "link_poses",
    "normalize_side",
    "rot_x",
    "rot_y",
    "rot_z",
    "whole_body_com",
]

#: The HOAP-2 kinematics (:class:`~zmpbench.robots.kinematics.LegKinematics` of ``HOAP2``).
LEGS = LegKinematics(HOAP2)


def hip_position(side: str) -> np.ndarray:
    """Hip joint centre (the meeting point of the three hip axes) in ROOT (m)."""
    return LEGS.hip_position(side)


def leg_fk(side: str, q: Sequence[float]) -> np.ndarray:
    """Sole-frame pose (4x4, m) relative to ROOT for leg angles ``q`` (6 values, rad, hip yaw first)."""
    return LEGS.leg_fk(side, q)


def leg_ik(side: str, pose: np.ndarray) -> np.ndarray:
    """Closed-form leg IK: the 6 angles (rad) that put the sole frame at ``pose`` (4x4, ROOT frame).

    The knee is taken bent forward (knee >= 0, the only branch its range allows). Raises
    :class:`UnreachableError` if the ankle is farther from the hip than thigh + shank, if the knee
    would leave its range, if any angle leaves its joint range, or (as a final guard) if FK of the
    result does not reproduce the target to 1e-9.
    """
    return LEGS.leg_ik(side, pose)


def link_poses(
    q: Mapping[str, float] | None = None, base: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """World (or ROOT, if ``base`` is None) 4x4 frames of every link for joint angles ``q`` (rad).

    Missing joints are taken as zero. Uses the link table of :mod:`params` (no PyBullet).
    """
    return LEGS.link_poses(q, base)


def whole_body_com(
    q: Mapping[str, float] | None = None, base: np.ndarray | None = None
) -> np.ndarray:
    """Mass-weighted whole-body CoM (m) in ROOT (or world, given the ROOT pose ``base``)."""
    return LEGS.whole_body_com(q, base)
