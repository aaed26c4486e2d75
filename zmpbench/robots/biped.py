""":class:`BipedRobot`: the :class:`~zmpbench.robots.base.Robot` of any
:class:`~zmpbench.robots.model.BipedDescription`.

Every robot package (``zmpbench/robots/<name>/``) subclasses it with its description, its
generated URDF and its registered name; HOAP-2 and the long-leg variant run through the same
code below. The walking crouch (:meth:`BipedRobot.crouch_pose`) and its CoM height
(:meth:`BipedRobot.walking_com_height`) are the walking controller's ``crouch_pose`` and
``walking_com_height`` made robot-neutral; for HOAP-2 they give bit-identical numbers (tested
while the controller still has its copies). The footstep region is derived from the leg IK
(:mod:`zmpbench.robots.reach`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from zmpbench.checks import in_range
from zmpbench.errors import ParameterError
from zmpbench.robots.base import FootstepRegion, Robot, Side, SoleGeometry, UnreachableError
from zmpbench.robots.kinematics import LegKinematics, normalize_side
from zmpbench.robots.leg_ik_batch import leg_ik_many
from zmpbench.robots.model import BipedDescription, leg_joint_names

#: Knee angle of the default standing pose [deg]: deep enough that HOAP-2 reaches a 0.1 m step
#: while the CoM is still over the rear foot (hip-ankle distance <= 0.192 m of the 0.2 m reach).
DEFAULT_KNEE_DEG = 70.0
#: Forward pitch of the pelvis in the default pose [deg] (as the Webots walking crouch).
DEFAULT_PELVIS_PITCH_DEG = 2.0
#: Accepted pelvis pitch of a crouch [deg].
PELVIS_PITCH_RANGE_DEG = (-30.0, 30.0)


class BipedRobot(Robot):
    """A :class:`Robot` built from a :class:`BipedDescription` (module docstring). Immutable.

    Args:
        description: the robot's figures.
        urdf_path: its generated URDF.
        kinematics: its :class:`LegKinematics` (default: built from ``description``).

    Attributes (besides :class:`Robot`'s):
        description: the :class:`BipedDescription`.
        links: its link table (:func:`~zmpbench.robots.model.build_links`), URDF order.
        total_mass: sum of the link masses [kg] (the URDF's).
    """

    #: The default crouch of :meth:`standing_pose` [deg]; a subclass may choose others.
    crouch_knee_deg: ClassVar[float] = DEFAULT_KNEE_DEG
    crouch_pelvis_pitch_deg: ClassVar[float] = DEFAULT_PELVIS_PITCH_DEG

    def __init__(
        self,
        description: BipedDescription,
        urdf_path: Path,
        kinematics: LegKinematics | None = None,
    ) -> None:
        kin = LegKinematics(description) if kinematics is None else kinematics
        if kin.description != description:
            raise ValueError("kinematics of another description")
        d = description
        set_ = object.__setattr__
        set_(self, "description", d)
        set_(self, "_kin", kin)
        set_(self, "urdf_path", Path(urdf_path))
        set_(self, "links", kin.links)
        set_(self, "joint_names", kin.joint_names)
        set_(self, "total_mass", kin.total_mass)
        set_(
            self,
            "sole",
            SoleGeometry(
                length=d.sole_size[0],
                width=d.sole_size[1],
                centre_ahead=d.sole_centre_ahead,
                ankle_to_sole=d.ankle_to_sole,
                pad_offsets=d.pad_offsets,
                pad_names=d.pad_names,
                pad_radius=d.pad_radius,
            ),
        )
        set_(self, "hip_spacing", d.hip_spacing)
        set_(self, "max_torque", d.max_torque)
        set_(self, "max_velocity", d.max_velocity)
        set_(
            self,
            "_limits",
            {lk.joint: lk.limit_rad for lk in kin.links if lk.joint_type == "revolute"},
        )
        set_(self, "_region", None)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable (cannot set {name!r})")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable (cannot delete {name!r})")

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, urdf_path={str(self.urdf_path)!r})"

    # -- joints ------------------------------------------------------------------------------
    def leg_joint_names(self, side: Side) -> tuple[str, ...]:
        return leg_joint_names(normalize_side(side))

    def joint_limits(self) -> dict[str, tuple[float, float]]:
        return dict(self._limits)

    # -- kinematics --------------------------------------------------------------------------
    def leg_fk(self, side: Side, q: Sequence[float]) -> np.ndarray:
        return self._kin.leg_fk(side, q)

    def leg_ik(self, side: Side, pose: np.ndarray) -> np.ndarray:
        return self._kin.leg_ik(side, pose)

    def leg_ik_clamped(self, side: Side, pose: np.ndarray) -> tuple[np.ndarray, bool]:
        return self._kin.leg_ik_clamped(side, pose)

    def leg_ik_many(
        self, side: Side, poses: np.ndarray
    ) -> tuple[np.ndarray, UnreachableError | None]:
        """:meth:`leg_ik` of a stack of poses (n, 4, 4) at once, bit for bit
        (:func:`~zmpbench.robots.leg_ik_batch.leg_ik_many`): the angles of the leading poses the
        leg reaches and the error of the first it does not (None if none)."""
        return leg_ik_many(self._kin, side, poses)

    def whole_body_com(
        self, pose: Mapping[str, float], base: np.ndarray | None = None
    ) -> np.ndarray:
        return self._kin.whole_body_com(pose, base)

    def link_poses(
        self, pose: Mapping[str, float], base: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        return self._kin.link_poses(pose, base)

    @property
    def reach(self) -> float:
        return self.description.reach

    # -- poses -------------------------------------------------------------------------------
    def rest_pose(self) -> dict[str, float]:
        """Every joint at zero except the description's ``rest_angles_deg`` (the arms) [rad]."""
        q = dict.fromkeys(self.joint_names, 0.0)
        for name, deg in self.description.rest_angles_deg:
            if name not in q:
                raise KeyError(f"{self.name}: rest angle of an unknown joint {name!r}")
            q[name] = math.radians(deg)
        return q

    def crouch_pose(
        self, knee_deg: float | None = None, pelvis_pitch_deg: float | None = None
    ) -> dict[str, float]:
        """:meth:`rest_pose` with both knees at ``knee_deg`` [deg] (default
        ``crouch_knee_deg``); hip pitch ``-knee/2`` and ankle pitch ``-knee/2 - pelvis_pitch``
        keep the soles level with the pelvis pitched ``pelvis_pitch_deg`` forward (default
        ``crouch_pelvis_pitch_deg``). The knee must lie in its joint range, the pitch in
        [-30, 30] deg (:class:`~zmpbench.errors.ParameterError`)."""
        knee_lo, knee_hi = self.description.leg_limits("R")["knee"]
        knee = in_range(
            "knee_deg",
            self.crouch_knee_deg if knee_deg is None else knee_deg,
            knee_lo,
            knee_hi,
            error=ParameterError,
        )
        pitch = in_range(
            "pelvis_pitch_deg",
            self.crouch_pelvis_pitch_deg if pelvis_pitch_deg is None else pelvis_pitch_deg,
            *PELVIS_PITCH_RANGE_DEG,
            error=ParameterError,
        )
        q = self.rest_pose()
        for s in ("r", "l"):
            q[f"{s}leg_hip_pitch"] = math.radians(-knee / 2.0)
            q[f"{s}leg_knee"] = math.radians(knee)
            q[f"{s}leg_ankle_pitch"] = math.radians(-knee / 2.0 - pitch)
        return q

    def standing_pose(self) -> dict[str, float]:
        """:meth:`crouch_pose` with its defaults (HOAP-2: knees 70 deg, pelvis pitched 2 deg)."""
        return self.crouch_pose()

    def walking_com_height(
        self, pose: Mapping[str, float] | None = None
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """``(H, offset, tilt)`` of a standing pose from the model's forward kinematics:
        ``H`` [m] is the whole-body CoM's height above the (flat, level) soles (the mean of the
        two legs'), ``offset`` (3,) [m] the CoM in the pelvis frame, ``tilt`` (3, 3) the pelvis
        orientation when the (right) sole is level. Default pose: :meth:`standing_pose`
        (HOAP-2: H = 0.2363 m)."""
        q = dict(self.standing_pose() if pose is None else pose)
        offset = self._kin.whole_body_com(q)
        heights, tilts = [], []
        for side in ("R", "L"):
            sole = self._kin.leg_fk(side, [q.get(n, 0.0) for n in leg_joint_names(side)])
            # world = pelvis * (sole level): pelvis rotation = sole_rot^T
            tilt = sole[:3, :3].T
            heights.append(float((tilt @ (offset - sole[:3, 3]))[2]))
            tilts.append(tilt)
        return float(np.mean(heights)), offset, tilts[0]

    def footstep_region(self) -> FootstepRegion:
        """The box of :func:`zmpbench.robots.reach.derive_footstep_region` (derived on the first
        call, then kept)."""
        if self._region is None:
            from zmpbench.robots.reach import derive_footstep_region

            object.__setattr__(self, "_region", derive_footstep_region(self))
        return self._region

    # -- links -------------------------------------------------------------------------------
    def pad_links(self, side: Side) -> tuple[str, ...]:
        s = normalize_side(side)
        return tuple(f"{s}LEG_FSR_{n}" for n in self.description.pad_names)

    def sole_link(self, side: Side) -> str:
        return f"{normalize_side(side)}LEGEE"

    def foot_links(self, side: Side) -> tuple[str, ...]:
        s = normalize_side(side)
        return (f"{s}LEG6", self.sole_link(s), *self.pad_links(s))
