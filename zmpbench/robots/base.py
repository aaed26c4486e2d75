"""The robot seam: what the simulation, the footstep planner and the analysis know of a robot.

A :class:`Robot` describes one biped with two 6-joint legs ending in flat soles that carry four
force-sensor pads each: its URDF, joints and limits, leg forward and inverse kinematics, the
model-side whole-body CoM, the sole and pad geometry, a standing (walking) pose, the CoM height
of that pose, the leg's reach and where the next foot may land relative to the support foot.
Everything outside ``zmpbench/robots/<name>/`` reaches a robot only through this interface
(:func:`zmpbench.robots.get_robot`); a test fails if the simulation, the planner or the terrain
code imports a particular robot's package.

Frames and units as in ``docs/hoap2_model.md``: metres, radians, kilograms; leg poses are 4x4
transforms of the sole frame (on the sole surface, under the ankle axes, axes along the foot)
relative to the pelvis frame; sides are ``"R"`` and ``"L"``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar, Literal

import numpy as np

from zmpbench.errors import ZmpBenchError

Side = Literal["R", "L"]


class KinematicsError(ZmpBenchError, ValueError):
    """Base class of kinematics errors (part of the zmpbench error family)."""


class UnreachableError(KinematicsError):
    """A leg target is outside the workspace or needs an angle outside a joint range.

    Attributes:
        side: ``"R"`` or ``"L"``.
        target: the requested 4x4 sole pose relative to the pelvis (copy).
        limit: which limit was hit (e.g. ``"reach"``, ``"knee"``, ``"lleg_hip_roll"``).
    """

    def __init__(self, side: str, target: np.ndarray, limit: str, detail: str) -> None:
        self.side = side
        self.target = np.array(target, dtype=float, copy=True)
        self.limit = limit
        p = self.target[:3, 3]
        super().__init__(
            f"{side} leg target position ({p[0]:.6f}, {p[1]:.6f}, {p[2]:.6f}) m, "
            f"rotation {np.array2string(self.target[:3, :3], precision=6, separator=', ')} "
            f"is unreachable: {limit}: {detail}"
        )


@dataclass(frozen=True)
class SoleGeometry:
    """A flat sole and its four force-sensor pads.

    Attributes:
        length, width: the sole's size [m].
        centre_ahead: the sole centre's distance ahead of the ankle axis (of the sole frame) [m].
        ankle_to_sole: the sole surface's distance below the ankle axes [m].
        pad_offsets: the pads' (x, y) from the sole centre [m], in the order of ``pad_names``.
        pad_names: e.g. ``("FL", "FR", "RL", "RR")``.
        pad_radius: the pads' contact radius [m] (0: points).
    """

    length: float
    width: float
    centre_ahead: float
    ankle_to_sole: float
    pad_offsets: tuple[tuple[float, float], ...]
    pad_names: tuple[str, ...]
    pad_radius: float = 0.0


@dataclass(frozen=True)
class FootstepRegion:
    """Where the next foot may land relative to the support foot (its sole-centre frame,
    ``y`` towards the swing foot's side), a box in (x, y, yaw).

    Attributes:
        x: (min, max) forward distance [m].
        y: (min, max) lateral distance towards the swing side [m] (min > 0 keeps the feet apart).
        yaw: (min, max) turn relative to the support foot [rad].
        z: (min, max) height difference [m].
    """

    x: tuple[float, float]
    y: tuple[float, float]
    yaw: tuple[float, float]
    z: tuple[float, float]

    def contains(self, dx: float, dy: float, dyaw: float = 0.0, dz: float = 0.0) -> bool:
        """Whether a landing at (dx, dy, dyaw, dz) from the support foot is inside the box."""
        return all(
            lo - 1e-12 <= v <= hi + 1e-12
            for v, (lo, hi) in zip(
                (dx, dy, dyaw, dz), (self.x, self.y, self.yaw, self.z), strict=True
            )
        )


class Robot(ABC):
    """One biped model (module docstring). Implementations are registered by name in
    :mod:`zmpbench.robots`.

    Attributes:
        name: registered name.
        urdf_path: the URDF the engines load.
        joint_names: every actuated joint, in the order of recorded joint arrays.
        sole: the sole and pad geometry (:class:`SoleGeometry`).
        hip_spacing: lateral distance between the two hip joints [m] (the natural step width).
        max_torque, max_velocity: actuator limits [N m], [rad/s].
        box_sole: (length, width, thickness, centre ahead of the ankle axis) [m] of the box sole
            the engines build for ``contact.sole = "box"`` (None: the sole's length, width and
            centre, :func:`zmpbench.sim.pybullet_sole.box_sole_of`).
    """

    name: ClassVar[str] = ""
    box_sole: ClassVar[tuple[float, float, float, float] | None] = None

    urdf_path: Path
    joint_names: tuple[str, ...]
    sole: SoleGeometry
    hip_spacing: float
    max_torque: float
    max_velocity: float

    # -- joints --------------------------------------------------------------------------------
    @abstractmethod
    def leg_joint_names(self, side: Side) -> tuple[str, ...]:
        """The six joints of a leg, hip yaw first (the column order of leg angles)."""

    @abstractmethod
    def joint_limits(self) -> Mapping[str, tuple[float, float]]:
        """Every actuated joint's range [rad]."""

    # -- kinematics ----------------------------------------------------------------------------
    @abstractmethod
    def leg_fk(self, side: Side, q: Sequence[float]) -> np.ndarray:
        """Sole-frame pose (4x4) relative to the pelvis for the leg angles ``q`` (6, rad)."""

    @abstractmethod
    def leg_ik(self, side: Side, pose: np.ndarray) -> np.ndarray:
        """The six angles that put the sole frame at ``pose`` (4x4, pelvis frame); raises
        :class:`~zmpbench.robots.UnreachableError` (naming the limit) rather than clip."""

    def leg_ik_many(
        self, side: Side, poses: np.ndarray
    ) -> tuple[np.ndarray, UnreachableError | None]:
        """:meth:`leg_ik` of a stack of poses (n, 4, 4): the angles (k, 6) of the leading ``k``
        poses the leg reaches and the :class:`UnreachableError` of pose ``k`` (None if
        ``k == n``). This default solves them one by one; a robot may do it at once."""
        out = []
        for pose in poses:
            try:
                out.append(self.leg_ik(side, pose))
            except UnreachableError as exc:
                return np.array(out).reshape(len(out), 6), exc
        return np.array(out).reshape(len(out), 6), None

    def leg_ik_clamped(self, side: Side, pose: np.ndarray) -> tuple[np.ndarray, bool]:
        """:meth:`leg_ik` held within the leg's limits instead of stopping, and whether it was
        (``feedback.ik_limits = "clamp"``); a robot without it cannot walk in that mode."""
        raise NotImplementedError(f"robot {self.name!r} has no clamped leg IK")

    @abstractmethod
    def whole_body_com(
        self, pose: Mapping[str, float], base: np.ndarray | None = None
    ) -> np.ndarray:
        """The model's whole-body CoM (3,) for joint angles ``pose`` [rad], in the pelvis frame,
        or in the world if ``base`` (the pelvis pose, 4x4) is given."""

    @abstractmethod
    def link_poses(
        self, pose: Mapping[str, float], base: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """Every URDF link frame's pose (4x4) for joint angles ``pose`` [rad], relative to the
        pelvis, or in the world if ``base`` (the pelvis pose) is given."""

    @property
    @abstractmethod
    def reach(self) -> float:
        """Longest hip-ankle distance of a leg [m] (thigh + shank)."""

    # -- poses -----------------------------------------------------------------------------------
    @abstractmethod
    def standing_pose(self) -> dict[str, float]:
        """The walking crouch every walk starts from: all joint angles [rad]."""

    @abstractmethod
    def crouch_pose(
        self, knee_deg: float | None = None, pelvis_pitch_deg: float | None = None
    ) -> dict[str, float]:
        """The walking crouch with both knees at ``knee_deg`` [deg] and the pelvis pitched
        ``pelvis_pitch_deg`` [deg] forward, the soles level (None: the robot's defaults, which
        give :meth:`standing_pose`); raises :class:`~zmpbench.errors.ParameterError` outside the
        robot's ranges."""

    @abstractmethod
    def walking_com_height(
        self, pose: Mapping[str, float] | None = None
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """``(H, offset, tilt)`` of a standing pose (default :meth:`standing_pose`): the CoM's
        height above the level soles [m], the CoM in the pelvis frame (3,) [m] and the pelvis
        orientation when the soles are level (3, 3)."""

    @abstractmethod
    def footstep_region(self) -> FootstepRegion:
        """Where the next foot may land relative to the support foot (:class:`FootstepRegion`)."""

    # -- links the simulation reads ----------------------------------------------------------
    @abstractmethod
    def pad_links(self, side: Side) -> tuple[str, ...]:
        """The URDF links of a foot's pads, in the order of ``sole.pad_names``."""

    @abstractmethod
    def sole_link(self, side: Side) -> str:
        """The URDF link of a foot's sole frame."""

    @abstractmethod
    def foot_links(self, side: Side) -> tuple[str, ...]:
        """Every URDF link of a foot that may touch the ground without it being a fall (the
        foot, its sole plate and its pads)."""
