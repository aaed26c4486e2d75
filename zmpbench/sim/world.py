"""The engine seam: what the control loop asks of a physics engine (:class:`World`).

The walking controller and the loop never call an engine themselves: they place the robot
(:meth:`World.reset_pose`), set the leg servos' targets (:meth:`World.set_leg_targets`), push the
pelvis (:meth:`World.apply_push`), step the physics (:meth:`World.step`) and read one
:class:`Measurement` after each step (:meth:`World.read`); :meth:`World.save_state` and
:meth:`World.restore_state` let a walk resume from a saved state (:mod:`zmpbench.sim.walk_loop`). A second engine implements the same
few methods (:mod:`zmpbench.sim.pybullet_world` is the first).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import TracebackType
from typing import Any

import numpy as np


@dataclass(slots=True)
class Measurement:
    """What the sensors and the simulated body give after one physics step (world frame).
    (A plain slotted record, not frozen: one is made per physics step.)

    Attributes:
        pad_forces: normal force of each pad [N], (8,): left FL FR RL RR, right FL FR RL RR.
        pad_positions: the pads' contact points [m], (8, 3), same order.
        sole_positions: sole-frame origins of the left and right foot [m], (2, 3).
        com: the simulated body's whole-body CoM [m], (3,) (ground truth).
        base_position: the pelvis link's inertial-frame position [m], (3,).
        base_orientation: its quaternion (x, y, z, w).
        joint_angles, joint_velocities, joint_torques: per joint of ``World.joint_names``
            [rad], [rad/s], [N m] (encoders and motor currents).
        illegal_contact: the first link other than a foot touching the ground, or None.
    """

    pad_forces: np.ndarray
    pad_positions: np.ndarray
    sole_positions: np.ndarray
    com: np.ndarray
    base_position: np.ndarray
    base_orientation: tuple[float, float, float, float]
    joint_angles: np.ndarray
    joint_velocities: np.ndarray
    joint_torques: np.ndarray
    illegal_contact: str | None


def standing_placement(
    robot: Any,
    joint_names: Sequence[str],
    joint_angles: Mapping[str, float],
    base_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ground_height: float = 0.0,
) -> tuple[dict[str, float], np.ndarray]:
    """The joint angles (every joint of ``joint_names``; not given: 0) and the pelvis pose (4x4)
    of :meth:`World.reset_pose`, the same for every engine: the pelvis tilted so that the mean
    sole normal is vertical, at (x, y, yaw) = ``base_pose``, at the height where the lowest pad
    point touches ``ground_height``. An unknown joint is a ParameterError."""
    from zmpbench.errors import ParameterError
    from zmpbench.frames import rot_z

    unknown = set(joint_angles) - set(joint_names)
    if unknown:
        raise ParameterError("joint_angles", sorted(unknown), f"joints among {list(joint_names)}")
    q = {n: float(joint_angles.get(n, 0.0)) for n in joint_names}
    frames = robot.link_poses(q)
    soles = [robot.sole_link(s) for s in ("R", "L")]
    n_mean = frames[soles[0]][:3, 2] + frames[soles[1]][:3, 2]
    n_mean /= np.linalg.norm(n_mean)
    r_base = rot_z(base_pose[2]) @ align(n_mean, np.array([0.0, 0.0, 1.0]))
    base = np.eye(4)
    base[:3, :3] = r_base
    base[:3, 3] = (base_pose[0], base_pose[1], 0.0)
    frames = robot.link_poses(q, base)
    r = robot.sole.pad_radius
    centre = np.array([0.0, 0.0, r, 1.0])
    pads = [n for s in ("R", "L") for n in robot.pad_links(s)]
    zmin = min(float((frames[n] @ centre)[2]) - r for n in pads)
    base[2, 3] += float(ground_height) - zmin
    return q, base


def align(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if np.linalg.norm(v) < 1e-15:
        return np.eye(3)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


class World(ABC):
    """One physics engine with one robot on one terrain (module docstring).

    Attributes:
        timestep: the physics step [s].
        joint_names: the robot's actuated joints, the column order of joint arrays.
        leg_joint_names: the 12 leg joints (right leg, then left) of :meth:`set_leg_targets`.
    """

    timestep: float
    joint_names: tuple[str, ...]
    leg_joint_names: tuple[str, ...]

    @abstractmethod
    def reset_pose(
        self,
        joint_angles: Mapping[str, float],
        base_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
        ground_height: float = 0.0,
    ) -> np.ndarray:
        """Stand the robot still with its soles on the ground at ``ground_height`` [m], pelvis
        at (x, y, yaw) = ``base_pose``; the joint angles become the servo targets. Returns the
        pelvis pose (4x4)."""

    @abstractmethod
    def set_leg_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Position [rad] and velocity [rad/s] targets (12,) of the leg servos."""

    @abstractmethod
    def set_joint_targets(self, targets: Mapping[str, float]) -> None:
        """Position targets [rad] by joint name (any actuated joint, arms included; zero
        velocity targets); joints not named keep theirs. An unknown name is a KeyError."""

    @abstractmethod
    def apply_push(self, force: tuple[float, float, float]) -> None:
        """A force [N] (world frame) on the pelvis for the next step."""

    @abstractmethod
    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` steps."""

    @abstractmethod
    def read(self) -> Measurement:
        """The measurement after the last step."""

    def step_record(self, rows: Any, k: int) -> tuple[Any, tuple, str | None]:
        """One physics step, its measurement written into row ``k`` of the open-loop recorder's
        arrays (``rows.com``, ``pad_f``, ``pad_p``, ``soles``, ``qa``, ``tau``: CoM, pad forces,
        pad positions, sole positions, joint angles, joint torques), and what the fall checks
        read: the pelvis position, its quaternion (x, y, z, w) and the illegal contact.

        This is :meth:`step` then :meth:`read`; an engine may do the same without making a
        :class:`Measurement` (MuJoCo does: the open-loop walk's hot path), bit for bit."""
        self.step()
        m = self.read()
        rows.com[k], rows.pad_f[k], rows.pad_p[k] = m.com, m.pad_forces, m.pad_positions
        rows.soles[k], rows.qa[k], rows.tau[k] = m.sole_positions, m.joint_angles, m.joint_torques
        return m.base_position, m.base_orientation, m.illegal_contact

    @abstractmethod
    def imu(self) -> tuple[np.ndarray, np.ndarray]:
        """The pelvis link's orientation (3, 3) and angular velocity (3,) [rad/s], world frame."""

    @abstractmethod
    def save_state(self) -> Any:
        """A token of the engine's whole state now (bodies, velocities, contacts, servo targets
        and internal servo state), for :meth:`restore_state`; cheap enough to take once per
        walk. Tokens stay valid until :meth:`close`."""

    @abstractmethod
    def restore_state(self, token: Any) -> None:
        """Put the engine back in the state of ``token`` (from :meth:`save_state` on this
        world; it can be restored again): the steps after it give the same numbers, bit for
        bit, as after the save. A token of another world is a ParameterError."""

    @abstractmethod
    def close(self) -> None:
        """Release the engine (idempotent)."""

    def __enter__(self) -> World:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
