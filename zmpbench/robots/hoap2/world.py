"""A minimal, deterministic PyBullet world with the HOAP-2 model on a flat plane.

Each :class:`HoapWorld` owns its own ``p.DIRECT`` client (``pybullet_utils.bullet_client``), never the
global default client, so worlds can coexist. The physics timestep defaults to 1 ms (1 kHz).
Joints are driven by PyBullet's ``POSITION_CONTROL`` motors, torque-limited to 9 N m and
velocity-limited to 5 rad/s (Webots actuator figures). PyBullet's motor asks for the joint velocity

    qdot_des = position_gain * (q_target - q) / dt + velocity_gain * (qdot_target - qdot) ...

so ``position_gain / dt`` is the servo bandwidth in 1/s. The default ``position_gain = 10 * dt``
matches the Webots motor (velocity = P * error with P = 10 1/s), which is what the recorded walk was
played on; stiffer servos (e.g. ``position_gain = 0.05`` at 1 ms, 50 1/s) are fine for controllers.

Units: m, rad, s, N, N m; poses are 4x4 homogeneous matrices in the world frame.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pybullet as p

from zmpbench.checks import positive
from zmpbench.robots.hoap2 import sensors
from zmpbench.robots.hoap2.params import (
    JOINT_NAMES,
    MAX_TORQUE_NM,
    MAX_VELOCITY_RAD_S,
    WEBOTS_POSITION_P,
)
from zmpbench.sim.pybullet_pose import pose_matrix
from zmpbench.sim.pybullet_world import PyBulletWorld

URDF_PATH = Path(__file__).with_name("hoap2.urdf")


class HoapWorld(PyBulletWorld):
    """The engine world (:class:`~zmpbench.sim.pybullet_world.PyBulletWorld`) with HOAP-2 and
    the by-name joint and link access the model tests and the Webots replay use.

    Args:
        timestep: physics step (s), default 1e-3 (1 kHz).
        position_gain: PyBullet motor position gain (dimensionless; bandwidth = gain / timestep
            in 1/s). Default ``10 * timestep`` (the Webots motor's P = 10 1/s).
        velocity_gain: PyBullet motor velocity gain (dimensionless), default 1.
        max_torque: motor torque limit (N m), default 9 (Webots).
        max_velocity: motor velocity limit (rad/s), default 5 (Webots).
        lateral_friction: Coulomb friction coefficient of the ground and the sensor pads.
        solver_iterations: PyBullet constraint-solver iterations.
        pad_stiffness, pad_damping: the pads' contact stiffness [N/m] and damping [N s/m]
            (None: PyBullet's rigid contact).
        urdf_path: URDF to load (default: the shipped model).
        terrain: a :class:`zmpbench.terrain.Terrain` to build instead of the flat plane;
            ``None``: the plane at z = 0.
        gui: open PyBullet's window (needs a display) instead of the headless DIRECT client; the
            physics and its numbers are the same.

    Attributes (besides the engine world's): ``robot`` and ``plane``, the PyBullet body ids of
    the robot and of the first ground body. Use as a context manager or call :meth:`close`.
    """

    def __init__(
        self,
        timestep: float = 1e-3,
        position_gain: float | None = None,
        velocity_gain: float = 1.0,
        max_torque: float = MAX_TORQUE_NM,
        max_velocity: float = MAX_VELOCITY_RAD_S,
        lateral_friction: float = 1.0,
        solver_iterations: int = 100,
        pad_stiffness: float | None = None,
        pad_damping: float | None = None,
        urdf_path: str | Path | None = None,
        terrain: object | None = None,
        gui: bool = False,
    ) -> None:
        from zmpbench.robots import get_robot

        positive("timestep", timestep)
        super().__init__(
            get_robot("hoap2"),
            timestep=timestep,
            position_gain=WEBOTS_POSITION_P * timestep if position_gain is None else position_gain,
            velocity_gain=velocity_gain,
            lateral_friction=lateral_friction,
            solver_iterations=solver_iterations,
            terrain=terrain,
            gui=gui,
            urdf_path=urdf_path,
        )
        self.max_torque = float(max_torque)
        self.max_velocity = float(max_velocity)
        self.robot: int = self.body
        self.plane: int = self.ground_bodies[0]
        if pad_stiffness is not None:
            for j in self.pads:
                self.client.changeDynamics(
                    self.body, j, contactStiffness=float(pad_stiffness),
                    contactDamping=float(pad_damping if pad_damping is not None else 0.0),
                )  # fmt: skip
        self._targets: dict[str, float] = dict.fromkeys(JOINT_NAMES, 0.0)
        self.set_joint_targets(self._targets)

    # --- stepping ---------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time since the world was made or last reset (s)."""
        return self.steps * self.timestep

    # --- joints ---------------------------------------------------------------------------
    def set_joint_targets(
        self,
        targets: Mapping[str, float],
        position_gain: float | None = None,
        velocity_gain: float | None = None,
    ) -> None:
        """Set position targets (rad) by joint name; joints not named keep their previous target.

        Raises KeyError for an unknown joint name. Gains default to the world's.
        """
        kp = self.position_gain if position_gain is None else float(position_gain)
        kd = self.velocity_gain if velocity_gain is None else float(velocity_gain)
        for name, q in targets.items():
            j = self.joint_index[name]
            self._targets[name] = float(q)
            self.client.setJointMotorControl2(
                self.body, j, p.POSITION_CONTROL, targetPosition=float(q), targetVelocity=0.0,
                positionGain=kp, velocityGain=kd, force=self.max_torque,
                maxVelocity=self.max_velocity,
            )  # fmt: skip

    @property
    def joint_targets(self) -> dict[str, float]:
        """Current position targets (rad)."""
        return dict(self._targets)

    def _named_joint_states(self) -> list:
        return self.client.getJointStates(self.body, [self.joint_index[n] for n in JOINT_NAMES])

    def joint_angles(self) -> dict[str, float]:
        """Joint angles (rad) by name."""
        return {n: s[0] for n, s in zip(JOINT_NAMES, self._named_joint_states(), strict=True)}

    def joint_velocities(self) -> dict[str, float]:
        """Joint velocities (rad/s) by name."""
        return {n: s[1] for n, s in zip(JOINT_NAMES, self._named_joint_states(), strict=True)}

    def joint_torques(self) -> dict[str, float]:
        """Motor torques (N m) applied during the last step, by name."""
        return {n: s[3] for n, s in zip(JOINT_NAMES, self._named_joint_states(), strict=True)}

    # --- poses ----------------------------------------------------------------------------
    def link_pose(self, name: str) -> np.ndarray:
        """World pose (4x4) of a link's URDF frame, e.g. ``"RLEGEE"`` (the right sole frame)."""
        j = self.link_index[name]
        if j == -1:
            return self.base_pose()
        st = self.client.getLinkState(self.body, j, computeForwardKinematics=True)
        return pose_matrix(st[4], st[5])

    def com(self) -> np.ndarray:
        """Whole-body centre of mass (m, world), mass-weighted over the links' CoM positions."""
        return self.read().com

    # --- sensors --------------------------------------------------------------------------
    def foot_forces(self) -> dict[str, np.ndarray]:
        """Pad normal forces (N) per foot; see :func:`sensors.foot_forces`."""
        return sensors.foot_forces(self)

    def sensor_zmp(self) -> sensors.ZmpReading:
        """Sensor ZMP; see :func:`sensors.sensor_zmp`."""
        return sensors.sensor_zmp(self)

    # --- reset ----------------------------------------------------------------------------
    def reset_pose(
        self,
        joint_angles: Mapping[str, float],
        base_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
        ground_height: float = 0.0,
    ) -> np.ndarray:
        """The engine world's reset (soles on the ground, clock at 0); the joint angles become
        the targets (joints not given: 0). An unknown joint is a KeyError."""
        unknown = set(joint_angles) - set(JOINT_NAMES)
        if unknown:
            raise KeyError(f"unknown joints: {sorted(unknown)}")
        base = super().reset_pose(joint_angles, base_pose, ground_height)
        self._targets = {n: float(joint_angles.get(n, 0.0)) for n in JOINT_NAMES}
        return base
