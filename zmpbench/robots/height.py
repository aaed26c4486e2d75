"""How far the CoM may rise and sink over a support foot: a robot's CoM height band, from its leg IK.

**The pose** (:func:`support_leg_angles`). The support sole flat at the origin, the robot in its
walking crouch (:meth:`~zmpbench.robots.base.Robot.standing_pose`) with the pelvis in the
crouch's orientation and the CoM at the crouch's place over that sole (the walking controller's
rule: pelvis = CoM - R offset, the pelvis-to-CoM offset and tilt of
:meth:`~zmpbench.robots.base.Robot.walking_com_height`), the whole body moved vertically by
``dz`` [m], so the CoM is ``H + dz`` above the sole. The support leg is solved by the robot's
closed-form IK (:meth:`~zmpbench.robots.base.Robot.leg_ik`): only its hip-ankle distance
changes with ``dz`` (the knee opens as the CoM rises).

**The band** (:func:`com_height_band`), ``[H - below, H + above]`` over the support sole:

* ``above``: the CoM rise at which the support knee has opened to ``min_knee_deg``
  (:data:`MIN_KNEE_DEG`, 40 deg), the margin kept below the straight-knee singularity. HOAP-2
  (0.1 m thigh and shank, 70 deg crouch): hip-ankle distance 2 (0.1) cos 20 deg = 0.1879 m, 94 %
  of the 0.2 m reach, against 0.1638 m in the crouch; the 12 mm left to the straight leg take a
  horizontal hip-ankle offset of 0.068 m (the trailing leg of a 0.125 m stairs step with the CoM
  midway) before the leg is straight, which a vertical-only check does not see.
* ``below``: the CoM drop at which the first joint of the support leg comes within
  ``limit_margin_deg`` (:data:`LIMIT_MARGIN_DEG`, 5 deg) of its range while the knee folds. A
  leg whose hip and ankle pitch share the bend meets the knee's limit (HOAP-2: 129 deg) last:
  HOAP-2's ankle pitch reaches its -60 deg first (at a knee of about 116 deg), so its bound is
  the ankle pitch at -55 deg; :attr:`HeightBand.lower_joint` says which joint it was.

Both are found by bisection on ``dz`` to :data:`TOL` and hold for either leg (the smaller band of
the two). Numbers for HOAP-2 (tested, round trip through the IK): ``above`` = 24.1 mm,
``below`` = 41.6 mm about H = 0.2363 m (``docs/robots.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from zmpbench.robots.base import Robot, Side, UnreachableError

#: Knee angle at the band's upper bound [deg] (module docstring).
MIN_KNEE_DEG = 40.0
#: Room left to a joint's range at the band's lower bound [deg].
LIMIT_MARGIN_DEG = 5.0
#: Bisection tolerance on the CoM height [m].
TOL = 1e-9
#: The knee's column in a leg's angles (hip yaw, hip roll, hip pitch, knee, ankle pitch, roll).
KNEE = 3
#: Farthest CoM move searched, as a share of the leg's reach.
SEARCH_SHARE = 1.0


@dataclass(frozen=True)
class HeightBand:
    """A robot's CoM height band about its walking height (module docstring).

    Attributes:
        height: H, the walking CoM height above the soles [m].
        below, above: how far the CoM may sink / rise over the support sole [m].
        min_knee_deg: the knee angle at ``height + above`` [deg].
        lower_joint: the joint that limits ``height - below`` (e.g. ``"rleg_ankle_pitch"``).
        limit_margin_deg: that joint's room to its range at ``height - below`` [deg].
    """

    height: float
    below: float
    above: float
    min_knee_deg: float
    lower_joint: str
    limit_margin_deg: float


def support_leg_angles(robot: Robot, dz: float, side: Side = "R") -> np.ndarray:
    """The support leg's six angles [rad] with the CoM ``dz`` [m] above the walking height, over
    the support sole as in the crouch (module docstring); raises
    :class:`~zmpbench.robots.base.UnreachableError`."""
    _h, _offset, tilt = robot.walking_com_height()
    q0 = robot.standing_pose()
    sole = robot.leg_fk(side, [q0[n] for n in robot.leg_joint_names(side)])
    target = sole.copy()
    # The body up by dz in the world is the sole down by dz, seen from the pelvis.
    target[:3, 3] = sole[:3, 3] - tilt.T @ np.array([0.0, 0.0, float(dz)])
    return robot.leg_ik(side, target)


def _room(robot: Robot, side: Side, q: np.ndarray) -> tuple[float, str]:
    """The smallest room [rad] of the leg's angles ``q`` to their ranges, and that joint."""
    limits = robot.joint_limits()
    rooms = [
        (min(a - limits[n][0], limits[n][1] - a), n)
        for n, a in zip(robot.leg_joint_names(side), q, strict=True)
    ]
    return min(rooms)


def _bisect(ok, lo: float, hi: float) -> float:  # noqa: ANN001
    """The boundary between ``ok(lo)`` (True) and ``ok(hi)`` (False), to :data:`TOL`."""
    while abs(hi - lo) > TOL:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def com_height_band(
    robot: Robot, min_knee_deg: float = MIN_KNEE_DEG, limit_margin_deg: float = LIMIT_MARGIN_DEG
) -> HeightBand:
    """The CoM height band of ``robot`` (module docstring); ValueError if the walking crouch
    itself is outside it (knee straighter than ``min_knee_deg`` or a joint within
    ``limit_margin_deg`` of its range)."""
    min_knee, margin = math.radians(min_knee_deg), math.radians(limit_margin_deg)
    h = robot.walking_com_height()[0]
    span = SEARCH_SHARE * robot.reach
    aboves, belows = [], []
    for side in ("R", "L"):

        def reach_ok(dz: float, side=side) -> bool:  # noqa: ANN001
            try:
                return support_leg_angles(robot, dz, side)[KNEE] >= min_knee
            except UnreachableError:
                return False

        def range_ok(dz: float, side=side) -> bool:  # noqa: ANN001
            try:
                return _room(robot, side, support_leg_angles(robot, dz, side))[0] >= margin
            except UnreachableError:
                return False

        if not (reach_ok(0.0) and range_ok(0.0)):
            raise ValueError(
                f"{robot.name}: the walking crouch is outside the band (knee >= {min_knee_deg} "
                f"deg, every joint {limit_margin_deg} deg inside its range)"
            )
        aboves.append(_bisect(reach_ok, 0.0, span))
        low = _bisect(range_ok, 0.0, -span)
        belows.append((-low, _room(robot, side, support_leg_angles(robot, low, side))[1]))
    below, joint = min(belows)
    return HeightBand(
        height=h,
        below=below,
        above=min(aboves),
        min_knee_deg=float(min_knee_deg),
        lower_joint=joint,
        limit_margin_deg=float(limit_margin_deg),
    )
