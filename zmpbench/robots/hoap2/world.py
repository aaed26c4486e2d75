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

import math
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType

import numpy as np
import pybullet as p
from pybullet_utils.bullet_client import BulletClient

from zmpbench.checks import positive
from zmpbench.robots.hoap2 import sensors
from zmpbench.robots.hoap2.kinematics import link_poses, rot_z
from zmpbench.robots.hoap2.params import (
    JOINT_NAMES,
    MAX_TORQUE_NM,
    MAX_VELOCITY_RAD_S,
    PAD_RADIUS_M,
    WEBOTS_POSITION_P,
)

URDF_PATH = Path(__file__).with_name("hoap2.urdf")
GRAVITY_M_S2 = 9.81


def _pose_matrix(pos: tuple[float, ...], quat: tuple[float, ...]) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    t[:3, 3] = pos
    return t


def _matrix_to_quat(r: np.ndarray) -> tuple[float, float, float, float]:
    """Rotation matrix -> (x, y, z, w) quaternion (robust, Shepperd's method)."""
    m = r
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = (
            0.25 * s,
            (m[2, 1] - m[1, 2]) / s,
            (m[0, 2] - m[2, 0]) / s,
            (m[1, 0] - m[0, 1]) / s,
        )
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (
            (m[2, 1] - m[1, 2]) / s,
            0.25 * s,
            (m[0, 1] + m[1, 0]) / s,
            (m[0, 2] + m[2, 0]) / s,
        )
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (
            (m[0, 2] - m[2, 0]) / s,
            (m[0, 1] + m[1, 0]) / s,
            0.25 * s,
            (m[1, 2] + m[2, 1]) / s,
        )
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (
            (m[1, 0] - m[0, 1]) / s,
            (m[0, 2] + m[2, 0]) / s,
            (m[1, 2] + m[2, 1]) / s,
            0.25 * s,
        )
    return (x, y, z, w)


def _align(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if np.linalg.norm(v) < 1e-15:
        return np.eye(3)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


class HoapWorld:
    """PyBullet world: a plane and one HOAP-2, stepped at ``timestep`` seconds.

    Args:
        timestep: physics step (s), default 1e-3 (1 kHz).
        position_gain: PyBullet motor position gain (dimensionless; bandwidth = gain / timestep
            in 1/s). Default ``10 * timestep`` (the Webots motor's P = 10 1/s).
        velocity_gain: PyBullet motor velocity gain (dimensionless), default 1.
        max_torque: motor torque limit (N m), default 9 (Webots).
        max_velocity: motor velocity limit (rad/s), default 5 (Webots).
        lateral_friction: Coulomb friction coefficient of the ground and the sensor pads.
        solver_iterations: PyBullet constraint-solver iterations.
        urdf_path: URDF to load (default: the shipped model).
        terrain: a :class:`zmpbench.terrain.Terrain` to build instead of the flat plane (its
            :meth:`~zmpbench.terrain.Terrain.build`); ``None``: the plane at z = 0.
        gui: open PyBullet's window (needs a display) instead of the headless DIRECT client; the
            physics and its numbers are the same.

    Use as a context manager (``with HoapWorld() as w: ...``) or call :meth:`close`.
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
        positive("timestep", timestep)
        self.timestep = float(timestep)
        self.position_gain = float(
            WEBOTS_POSITION_P * timestep if position_gain is None else position_gain
        )
        self.velocity_gain = float(velocity_gain)
        self.max_torque = float(max_torque)
        self.max_velocity = float(max_velocity)
        self.client = BulletClient(connection_mode=p.GUI if gui else p.DIRECT)
        c = self.client
        c.resetSimulation()
        c.setPhysicsEngineParameter(
            fixedTimeStep=self.timestep,
            numSolverIterations=solver_iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
        )
        c.setGravity(0.0, 0.0, -GRAVITY_M_S2)
        if terrain is None:
            plane_shape = c.createCollisionShape(p.GEOM_PLANE)
            self.plane: int = c.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=plane_shape)
            c.changeDynamics(self.plane, -1, lateralFriction=lateral_friction, restitution=0.0)
            #: Static bodies the robot stands on (the plane, or the terrain's bodies).
            self.ground_bodies: tuple[int, ...] = (self.plane,)
        else:
            self.ground_bodies = tuple(terrain.build(c, lateral_friction=lateral_friction))
            self.plane = self.ground_bodies[0]
        self.terrain = terrain
        path = Path(urdf_path) if urdf_path is not None else URDF_PATH
        self.robot: int = c.loadURDF(
            str(path), basePosition=(0.0, 0.0, 0.3), flags=p.URDF_USE_INERTIA_FROM_FILE
        )
        self.link_index: dict[str, int] = {c.getBodyInfo(self.robot)[0].decode(): -1}
        self.joint_index: dict[str, int] = {}
        for j in range(c.getNumJoints(self.robot)):
            info = c.getJointInfo(self.robot, j)
            self.link_index[info[12].decode()] = j
            if info[2] == p.JOINT_REVOLUTE:
                self.joint_index[info[1].decode()] = j
        if tuple(self.joint_index) != JOINT_NAMES:
            raise RuntimeError("URDF joints do not match params.JOINT_NAMES; rebuild the URDF")
        self.joint_names: tuple[str, ...] = JOINT_NAMES
        for name in self.link_index:
            if "_FSR_" in name:
                c.changeDynamics(
                    self.robot, self.link_index[name], lateralFriction=lateral_friction
                )
                if pad_stiffness is not None:
                    c.changeDynamics(
                        self.robot,
                        self.link_index[name],
                        contactStiffness=float(pad_stiffness),
                        contactDamping=float(pad_damping if pad_damping is not None else 0.0),
                    )
        dyn = c.getDynamicsInfo(self.robot, -1)
        self._base_local_inertial = _pose_matrix(dyn[3], dyn[4])
        self._masses = {
            j: c.getDynamicsInfo(self.robot, j)[0] for j in range(c.getNumJoints(self.robot))
        }
        self._base_mass: float = dyn[0]
        self.total_mass: float = self._base_mass + sum(self._masses.values())
        self._targets: dict[str, float] = dict.fromkeys(JOINT_NAMES, 0.0)
        self.steps = 0
        self.set_joint_targets(self._targets)

    # --- lifecycle --------------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if getattr(self, "client", None) is not None:
            try:
                self.client.disconnect()
            finally:
                self.client = None  # type: ignore[assignment]

    def __enter__(self) -> HoapWorld:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # --- stepping ---------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time since the world was made or last reset (s)."""
        return self.steps * self.timestep

    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` timesteps."""
        for _ in range(n):
            self.client.stepSimulation()
        self.steps += n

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
                self.robot,
                j,
                p.POSITION_CONTROL,
                targetPosition=float(q),
                targetVelocity=0.0,
                positionGain=kp,
                velocityGain=kd,
                force=self.max_torque,
                maxVelocity=self.max_velocity,
            )

    @property
    def joint_targets(self) -> dict[str, float]:
        """Current position targets (rad)."""
        return dict(self._targets)

    def joint_angles(self) -> dict[str, float]:
        """Joint angles (rad) by name."""
        st = self.client.getJointStates(self.robot, [self.joint_index[n] for n in JOINT_NAMES])
        return {n: s[0] for n, s in zip(JOINT_NAMES, st, strict=True)}

    def joint_velocities(self) -> dict[str, float]:
        """Joint velocities (rad/s) by name."""
        st = self.client.getJointStates(self.robot, [self.joint_index[n] for n in JOINT_NAMES])
        return {n: s[1] for n, s in zip(JOINT_NAMES, st, strict=True)}

    def joint_torques(self) -> dict[str, float]:
        """Motor torques (N m) applied during the last step, by name."""
        st = self.client.getJointStates(self.robot, [self.joint_index[n] for n in JOINT_NAMES])
        return {n: s[3] for n, s in zip(JOINT_NAMES, st, strict=True)}

    # --- poses ----------------------------------------------------------------------------
    def base_pose(self) -> np.ndarray:
        """World pose (4x4) of the ROOT (pelvis) link frame (not its inertial frame)."""
        pos, quat = self.client.getBasePositionAndOrientation(self.robot)
        return _pose_matrix(pos, quat) @ np.linalg.inv(self._base_local_inertial)

    def link_pose(self, name: str) -> np.ndarray:
        """World pose (4x4) of a link's URDF frame, e.g. ``"RLEGEE"`` (the right sole frame)."""
        j = self.link_index[name]
        if j == -1:
            return self.base_pose()
        st = self.client.getLinkState(self.robot, j, computeForwardKinematics=True)
        return _pose_matrix(st[4], st[5])

    def com(self) -> np.ndarray:
        """Whole-body centre of mass (m, world), mass-weighted over the links' CoM positions."""
        c = self.client
        acc = self._base_mass * np.array(c.getBasePositionAndOrientation(self.robot)[0])
        idx = [j for j, m in self._masses.items() if m > 0]
        for j, st in zip(
            idx, c.getLinkStates(self.robot, idx, computeForwardKinematics=True), strict=True
        ):
            acc += self._masses[j] * np.array(st[0])
        return acc / self.total_mass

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
        """Place the robot standing still with the soles on the ground; return the ROOT pose (4x4).

        Sets every joint to ``joint_angles`` (rad; joints not given are set to 0) and makes them the
        motor targets. The pelvis is tilted so that the mean sole normal is vertical, turned by the
        yaw ``base_pose[2]`` (rad) and put at ``base_pose[:2]`` (m), at the height where the lowest
        point of a sensor pad touches z = ``ground_height`` [m] (default 0). Velocities are zeroed
        and the clock restarts at 0.
        """
        unknown = set(joint_angles) - set(JOINT_NAMES)
        if unknown:
            raise KeyError(f"unknown joints: {sorted(unknown)}")
        q = {n: float(joint_angles.get(n, 0.0)) for n in JOINT_NAMES}
        frames = link_poses(q)
        n_mean = frames["RLEGEE"][:3, 2] + frames["LLEGEE"][:3, 2]
        n_mean /= np.linalg.norm(n_mean)
        r_base = rot_z(base_pose[2]) @ _align(n_mean, np.array([0.0, 0.0, 1.0]))
        base = np.eye(4)
        base[:3, :3] = r_base
        base[:3, 3] = (base_pose[0], base_pose[1], 0.0)
        frames = link_poses(q, base)
        centre = np.array([0.0, 0.0, PAD_RADIUS_M, 1.0])
        zmin = min(float((f @ centre)[2]) - PAD_RADIUS_M for k, f in frames.items() if "_FSR_" in k)
        base[2, 3] += float(ground_height) - zmin
        c = self.client
        for n in JOINT_NAMES:
            c.resetJointState(self.robot, self.joint_index[n], q[n], 0.0)
        inertial = base @ self._base_local_inertial
        c.resetBasePositionAndOrientation(
            self.robot, inertial[:3, 3], _matrix_to_quat(inertial[:3, :3])
        )
        c.resetBaseVelocity(self.robot, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        self.set_joint_targets(q)
        self.steps = 0
        return base
