"""The PyBullet engine behind the :class:`~zmpbench.sim.world.World` seam, for any
:class:`~zmpbench.robots.Robot`.

Each :class:`PyBulletWorld` owns its own client (``p.DIRECT``, or ``p.GUI`` to watch), never the
global one, so worlds coexist. Fixed step ``timestep`` (1 kHz by default), deterministic overlapping
pairs, no sub-steps. Joints are ``POSITION_CONTROL`` servos limited to the robot's torque and
velocity; PyBullet's motor asks for ``qdot_des = position_gain * (q_target - q) / dt +
velocity_gain * (qdot_target - qdot)``, so ``position_gain / dt`` is the servo bandwidth [1/s].

:meth:`PyBulletWorld.read` takes one ``getContactPoints`` call per ground body, one
``getLinkStates`` call for the massive links, the pads and the soles, and one ``getJointStates``
call: the sensor pads' normal forces and contact points, the whole-body CoM (mass-weighted link
CoMs), the joints' encoders and torques, and the first non-foot link touching the ground.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from functools import partial
from typing import Any

import numpy as np
import pybullet as p
from pybullet_utils.bullet_client import BulletClient

from zmpbench.checks import boolean, in_range, non_negative, positive
from zmpbench.errors import ParameterError
from zmpbench.sim.joint_lock import check_locked, locked_urdf, upper_body_angles
from zmpbench.sim.pybullet_pose import matrix_to_quat, pose_matrix  # noqa: F401  (re-exported)
from zmpbench.sim.pybullet_sensing import PyBulletSensing
from zmpbench.sim.pybullet_sole import box_sole_urdf, foot_damping
from zmpbench.sim.pybullet_solver import configure_solver
from zmpbench.sim.world import World, standing_placement

GRAVITY_M_S2 = 9.81
SIDES = ("L", "R")  # the order of pads and soles in a Measurement: left foot, then right


class PyBulletWorld(PyBulletSensing, World):
    """PyBullet, one robot, a plane or a terrain.

    Args:
        robot: the :class:`~zmpbench.robots.Robot` (its URDF, joints, pads, soles, limits).
        timestep: physics step [s].
        position_gain, velocity_gain: the servos' PyBullet gains (bandwidth = position_gain /
            timestep in 1/s).
        lateral_friction: Coulomb friction of the ground and the pads.
        solver_iterations: PyBullet's constraint-solver iterations (with ``solver="dantzig"``:
            those of the fallback if the pivoting fails).
        terrain: a :class:`zmpbench.terrain.Terrain` to build instead of the plane at z = 0.
        gui: open PyBullet's window (needs a display); the numbers are the same as headless.
        urdf_path: another URDF of the same robot (default ``robot.urdf_path``).
        sole: ``"pads"`` (the four sensor pads touch the ground) or ``"box"`` (a box sole does,
            the readings are its contact forces split onto the pads, :mod:`.pybullet_sole`).
        contact_stiffness, contact_damping: the spring [N/m] and damper [N s/m] per contact point
            of the feet's ground contact, both or neither (None: PyBullet's rigid contact).
        servo_model: ``"stiff"`` (position and velocity targets at ``position_gain`` and
            ``velocity_gain``) or ``"webots"`` (Webots' motor: commanded velocity
            ``P (q_target - q)``, P = :data:`~zmpbench.sim.settings.WEBOTS_MOTOR_P`, clipped at
            the robot's velocity limit, torque at most the robot's limit; no velocity target;
            ``position_gain`` and ``velocity_gain`` are then unused).
        locked_joints: joint name -> angle [rad] of joints loaded as fixed joints at that angle
            (:mod:`.joint_lock`; ``servo.lock_upper_body``); they are read at that angle with
            zero velocity and torque, and cannot be given another angle.
        solver, cfm: the constraint solver (``"si"``, PyBullet's sequential impulse, or
            ``"dantzig"``, Bullet's direct MLCP solver) and its global constraint-force mixing
            (:mod:`.pybullet_solver`).
        friction_anchor: Bullet's friction anchor on the links that touch the ground: a resting
            contact keeps its first point, so static friction holds the foot where it landed
            instead of letting it creep at the velocity level (``contact.friction_anchor``).
    """

    def __init__(
        self,
        robot: Any,
        timestep: float = 1e-3,
        position_gain: float = 0.5,
        velocity_gain: float = 1.0,
        lateral_friction: float = 1.0,
        solver_iterations: int = 100,
        terrain: Any = None,
        gui: bool = False,
        urdf_path: Any = None,
        sole: str = "pads",
        contact_stiffness: float | None = None,
        contact_damping: float | None = None,
        servo_model: str = "stiff",
        locked_joints: Mapping[str, float] | None = None,
        solver: str = "si",
        cfm: float = 0.0,
        friction_anchor: bool = False,
    ) -> None:
        from zmpbench.robots import Robot
        from zmpbench.sim.settings import SERVO_MODELS, SOLES, WEBOTS_MOTOR_P
        from zmpbench.terrain.base import check_terrain

        if not isinstance(robot, Robot):
            raise ParameterError("robot", type(robot).__name__, "a zmpbench.robots.Robot")
        self.robot_model = robot
        self.timestep = positive("timestep", timestep, ParameterError)
        self.position_gain = positive("position_gain", position_gain, ParameterError)
        self.velocity_gain = non_negative("velocity_gain", velocity_gain, ParameterError)
        if sole not in SOLES:
            raise ParameterError("sole", sole, f"one of {list(SOLES)}")
        if servo_model not in SERVO_MODELS:
            raise ParameterError("servo_model", servo_model, f"one of {list(SERVO_MODELS)}")
        if (contact_stiffness is None) != (contact_damping is None):
            raise ParameterError(
                "contact_stiffness", contact_stiffness, "set together with contact_damping"
            )
        if contact_stiffness is not None:
            contact_stiffness = in_range("contact_stiffness", contact_stiffness, 0.0, 1e9,
                                         low_open=True, error=ParameterError)  # fmt: skip
            contact_damping = in_range("contact_damping", contact_damping, 0.0, 1e7,
                                       error=ParameterError)  # fmt: skip
        self.sole = sole
        self.servo_model = servo_model
        self.contact_stiffness, self.contact_damping = contact_stiffness, contact_damping
        if servo_model == "webots":
            self.position_gain, self.velocity_gain = WEBOTS_MOTOR_P * self.timestep, 1.0
        self._feedforward = servo_model == "stiff"
        lateral_friction = in_range("lateral_friction", lateral_friction, 0.0, 10.0,
                                    low_open=True, error=ParameterError)  # fmt: skip
        check_terrain(terrain)
        self.locked = check_locked(locked_joints, robot)
        self.max_torque = float(robot.max_torque)
        self.max_velocity = float(robot.max_velocity)
        friction_anchor = boolean("friction_anchor", friction_anchor, ParameterError)
        if boolean("gui", gui, ParameterError):
            from zmpbench.sim.display import require_gui

            require_gui()  # a GUI connection that fails would end the interpreter
        self.client = BulletClient(connection_mode=p.GUI if gui else p.DIRECT)
        c = self.client
        c.resetSimulation()
        configure_solver(c, self.timestep, solver, cfm, solver_iterations)
        c.setGravity(0.0, 0.0, -GRAVITY_M_S2)
        if terrain is None:
            plane_shape = c.createCollisionShape(p.GEOM_PLANE)
            plane = c.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=plane_shape)
            c.changeDynamics(plane, -1, lateralFriction=lateral_friction, restitution=0.0)
            self.ground_bodies: tuple[int, ...] = (plane,)
        else:
            self.ground_bodies = tuple(build_terrain(c, terrain, lateral_friction))
        self.terrain = terrain
        urdf = str(robot.urdf_path if urdf_path is None else urdf_path)
        temporary = []
        try:
            if self.locked:
                urdf = locked_urdf(urdf, self.locked)
                temporary.append(urdf)
            if sole == "box":
                urdf = box_sole_urdf(urdf, robot)
                temporary.append(urdf)
            self.body = c.loadURDF(
                urdf, basePosition=(0.0, 0.0, 0.3), flags=p.URDF_USE_INERTIA_FROM_FILE
            )
        finally:
            for path in temporary:
                os.remove(path)
        self.link_index: dict[str, int] = {c.getBodyInfo(self.body)[0].decode(): -1}
        self.joint_index: dict[str, int] = {}
        for j in range(c.getNumJoints(self.body)):
            info = c.getJointInfo(self.body, j)
            self.link_index[info[12].decode()] = j
            if info[2] == p.JOINT_REVOLUTE:
                self.joint_index[info[1].decode()] = j
        if tuple(self.joint_index) != tuple(n for n in robot.joint_names if n not in self.locked):
            raise RuntimeError(f"{robot.urdf_path}: URDF joints do not match the robot's")
        self.joint_names = tuple(robot.joint_names)
        self.leg_joint_names = robot.leg_joint_names("R") + robot.leg_joint_names("L")
        li = self.link_index
        self.pads = [li[n] for s in SIDES for n in robot.pad_links(s)]
        self.soles = [li[robot.sole_link(s)] for s in SIDES]
        # the links that touch the ground: the pads, or the box soles (the pads then collide
        # with nothing)
        self.ground_links = list(self.pads if sole == "pads" else self.soles)
        if sole == "box":
            for j in self.pads:
                c.setCollisionFilterGroupMask(self.body, j, 0, 0)
        for j in self.ground_links:
            c.changeDynamics(self.body, j, lateralFriction=lateral_friction)
            if friction_anchor:
                c.changeDynamics(self.body, j, frictionAnchor=1)
            if contact_stiffness is not None:
                c.changeDynamics(
                    self.body, j, contactStiffness=contact_stiffness,
                    contactDamping=foot_damping(contact_damping),
                )  # fmt: skip
        self._sole_slot = {j: k for k, j in enumerate(self.soles)}
        centre = robot.sole.centre_ahead
        self._sensor_xy = np.array([(centre + dx, dy) for dx, dy in robot.sole.pad_offsets])
        self._pad_slot = {j: k for k, j in enumerate(self.pads)}
        self._allowed = {li[n] for s in SIDES for n in robot.foot_links(s)} | set(self.pads)
        self._names = {v: k for k, v in li.items()}
        dyn = c.getDynamicsInfo(self.body, -1)
        self._base_local_inertial = pose_matrix(dyn[3], dyn[4])
        masses = {j: c.getDynamicsInfo(self.body, j)[0] for j in range(c.getNumJoints(self.body))}
        self._massive = [j for j, m in masses.items() if m > 0.0]
        self._base_mass = dyn[0]
        self._masses = np.array([masses[j] for j in self._massive])
        self.total_mass = self._base_mass + float(self._masses.sum())
        self._state_links = self._massive + self.pads + self.soles
        nm = len(self._massive)
        self._sl_pads = slice(nm, nm + len(self.pads))
        self._sl_soles = slice(nm + len(self.pads), nm + len(self.pads) + 2)
        self._joints = [self.joint_index[n] for n in self.joint_names if n not in self.locked]
        # with locked joints: the movable joints' columns in the Measurement's joint arrays, and
        # the locked joints' fixed angles in the others
        self._movable = np.array(
            [i for i, n in enumerate(self.joint_names) if n not in self.locked]
        )
        self._locked_q = np.array([self.locked.get(n, 0.0) for n in self.joint_names])
        self._legs = [self.joint_index[n] for n in self.leg_joint_names]
        self._push: tuple[float, float, float] | None = None
        self.steps = 0
        # the per-step calls, bound once (the client wrapper builds a partial on every access)
        cid = c._client
        self._step = partial(p.stepSimulation, physicsClientId=cid)
        self._contacts = partial(p.getContactPoints, physicsClientId=cid)
        self._link_states = partial(p.getLinkStates, physicsClientId=cid)
        self._base = partial(p.getBasePositionAndOrientation, physicsClientId=cid)
        self._joint_states = partial(p.getJointStates, physicsClientId=cid)
        self._motor = partial(p.setJointMotorControl2, physicsClientId=cid)
        self._motor_array = partial(p.setJointMotorControlArray, physicsClientId=cid)

    @classmethod
    def from_settings(
        cls,
        settings: Any,
        robot: Any,
        terrain: Any = None,
        gui: bool = False,
        pose: Mapping[str, float] | None = None,
    ) -> PyBulletWorld:
        """The world a walk with these :class:`~zmpbench.sim.settings.WalkSettings` runs in.
        ``pose``: the walk's initial joint angles (default the robot's standing pose), at which
        ``servo.lock_upper_body`` fixes the joints that are not the legs'."""
        from zmpbench.sim.settings import servo_gain

        locked = upper_body_angles(robot, pose) if settings.servo.lock_upper_body else None
        return cls(
            robot,
            timestep=settings.timing.physics_dt,
            position_gain=servo_gain(settings),
            velocity_gain=settings.servo.velocity_gain,
            lateral_friction=settings.contact.lateral_friction,
            solver_iterations=settings.contact.solver_iterations,
            terrain=terrain,
            gui=gui,
            sole=settings.contact.sole,
            contact_stiffness=settings.contact.stiffness,
            contact_damping=settings.contact.damping,
            servo_model=settings.servo.model,
            locked_joints=locked,
            solver=settings.contact.solver,
            cfm=settings.contact.cfm,
            friction_anchor=settings.contact.friction_anchor,
        )

    # -- the World interface -------------------------------------------------------------------
    def reset_pose(
        self,
        joint_angles: Mapping[str, float],
        base_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
        ground_height: float = 0.0,
    ) -> np.ndarray:
        """See :meth:`World.reset_pose`: the pelvis is tilted so that the mean sole normal is
        vertical, and put at the height where the lowest pad point touches ``ground_height``."""
        names = self.joint_names
        q, base = standing_placement(
            self.robot_model, names, joint_angles, base_pose, ground_height
        )
        c = self.client
        for n, angle in self.locked.items():
            if q[n] != angle:
                raise ParameterError(
                    f"joint_angles[{n!r}]", q[n], f"{angle!r}, the angle the joint is locked at"
                )
        names = [n for n in names if n not in self.locked]
        for n in names:
            c.resetJointState(self.body, self.joint_index[n], q[n], 0.0)
        inertial = base @ self._base_local_inertial
        c.resetBasePositionAndOrientation(
            self.body, inertial[:3, 3], matrix_to_quat(inertial[:3, :3])
        )
        c.resetBaseVelocity(self.body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        for n in names:
            c.setJointMotorControl2(
                self.body, self.joint_index[n], p.POSITION_CONTROL, targetPosition=q[n],
                targetVelocity=0.0, positionGain=self.position_gain,
                velocityGain=self.velocity_gain, force=self.max_torque,
                maxVelocity=self.max_velocity,
            )  # fmt: skip
        self.steps = 0
        return base

    def set_leg_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        if not self._feedforward:  # Webots' motor takes a position only
            qd = np.zeros(len(self._legs))
        # one call for the 12 legs; the velocity clamp (maxVelocity, not an argument of the array
        # call) is the one reset_pose set on every motor: PyBullet keeps it until set again
        n = len(self._legs)
        self._motor_array(self.body, self._legs, p.POSITION_CONTROL, targetPositions=list(q[:n]),
                          targetVelocities=list(qd[:n]), forces=[self.max_torque] * n,
                          positionGains=[self.position_gain] * n,
                          velocityGains=[self.velocity_gain] * n)  # fmt: skip

    def set_joint_targets(self, targets: Mapping[str, float]) -> None:
        for name, q in targets.items():
            if name in self.locked:
                if float(q) != self.locked[name]:
                    raise ParameterError(
                        f"targets[{name!r}]", q, f"{self.locked[name]!r}, the locked angle"
                    )
                continue
            self._motor(
                self.body, self.joint_index[name], p.POSITION_CONTROL, targetPosition=float(q),
                targetVelocity=0.0, positionGain=self.position_gain,
                velocityGain=self.velocity_gain, force=self.max_torque,
                maxVelocity=self.max_velocity,
            )  # fmt: skip

    def apply_push(self, force: tuple[float, float, float]) -> None:
        c = self.client
        at = c.getBasePositionAndOrientation(self.body)[0]
        c.applyExternalForce(self.body, -1, force, at, p.WORLD_FRAME)

    def step(self, n: int = 1) -> None:
        step = self._step
        for _ in range(n):
            step()
        self.steps += n

    def save_state(self) -> tuple[int, int, int]:
        """``p.saveState`` (bodies, velocities, contact points for the solver's warm start) with
        the step count. The motors' targets are not in it: the loop sets the legs' at every
        control tick, and the others keep the targets of :meth:`reset_pose`."""
        return (id(self), self.client.saveState(), self.steps)

    def restore_state(self, token: Any) -> None:
        if not (isinstance(token, tuple) and len(token) == 3 and token[0] == id(self)):
            raise ParameterError("token", token, "a token of save_state() on this world")
        self.client.restoreState(stateId=token[1])
        self.steps = token[2]

    def close(self) -> None:
        if getattr(self, "client", None) is not None:
            try:
                self.client.disconnect()
            finally:
                self.client = None  # type: ignore[assignment]

    # -- extras for figures and tests ------------------------------------------------------------
    def base_pose(self) -> np.ndarray:
        """World pose (4x4) of the pelvis link frame (not its inertial frame)."""
        pos, quat = self.client.getBasePositionAndOrientation(self.body)
        return pose_matrix(pos, quat) @ np.linalg.inv(self._base_local_inertial)


def build_terrain(client: Any, terrain: Any, lateral_friction: float) -> tuple[int, ...]:
    """The terrain's static bodies in ``client`` (ground plane first when there is one)."""
    return tuple(terrain.build(client, lateral_friction=lateral_friction))
