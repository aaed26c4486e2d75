"""The MuJoCo engine behind the :class:`~zmpbench.sim.world.World` seam, for any
:class:`~zmpbench.robots.Robot` (the model: :mod:`zmpbench.sim.mujoco_model`).

Fixed step ``timestep``, ``implicitfast`` integration, elliptic friction cones, MuJoCo's Newton
solver; single-threaded and deterministic (same calls, identical arrays).

**Servos.** Every joint's servo is a joint-equality constraint solved with the contacts
(:func:`~zmpbench.sim.mujoco_model.servo_solref`) whose reference acceleration drives the next
velocity to ``lambda`` times the angle error, PyBullet's velocity-level law, with ``lambda`` the
bandwidth (``servo.model = "stiff"``: ``servo.bandwidth``; ``"webots"``: Webots' P = 10 1/s). The
stiff servo's target leads by its lag ``1 / lambda`` times the target velocity (velocity
feed-forward), Webots' does not. The commanded next velocity stays within the velocity limit and
within ``max_torque h / M_jj`` of the joint's velocity (what the torque limit can do in one step
with the other joints held, ``M_jj`` at the pose of :meth:`MuJoCoWorld.reset_pose`); a servo whose
torque still exceeds the torque limit gives way to its motor at the limit until the joint reaches
the commanded velocity.
MuJoCo's velocity actuators were tried first and rang or chattered against the contacts
(``docs/simulation.md``).

**Measurement.** After each step the model's positions are brought up to date
(``mj_kinematics``, ``mj_comPos``), so the CoM, pelvis and sole frames are those of the new state
(as PyBullet's link states); the contacts and their forces are those the step was computed with
(as PyBullet's contact points). The whole-body CoM is MuJoCo's ``subtree_com`` of the root. The
readings themselves: :mod:`zmpbench.sim.mujoco_sensing`.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from zmpbench.checks import boolean, in_range, integer, positive
from zmpbench.errors import ParameterError
from zmpbench.sim.joint_lock import check_locked, upper_body_angles
from zmpbench.sim.mujoco_model import (
    build_model,
    joint_dof_address,
    joint_qpos_address,
)
from zmpbench.sim.mujoco_sensing import MuJoCoSensing
from zmpbench.sim.mujoco_servo import MuJoCoServo
from zmpbench.sim.world import World, standing_placement

SIDES = ("L", "R")  # the order of pads and soles in a Measurement: left foot, then right
#: Webots' motor model (``servo.model = "webots"``): P [1/s] of its position control.
WEBOTS_SERVO_P = 10.0
SOLES = ("pads", "box")
SERVO_MODELS = ("stiff", "webots")


#: The servo state :meth:`MuJoCoWorld.save_state` keeps beside ``MjData``.
_SERVO_STATE = ("_q_target", "_qd_target", "_push", "_sat", "_saturated", "_tau", "steps")


class MuJoCoWorld(MuJoCoServo, MuJoCoSensing, World):
    """MuJoCo, one robot, a plane or a terrain.

    Args:
        robot: the :class:`~zmpbench.robots.Robot`.
        timestep: physics step [s].
        servo_model: ``"stiff"`` or ``"webots"`` (module docstring).
        bandwidth: the stiff servo's bandwidth [1/s].
        sole: ``"pads"`` or ``"box"``.
        stiffness, damping: the contact's spring [N/m] and damper [N s/m] per contact point, or
            None (both) for the stiff default (:mod:`zmpbench.sim.mujoco_model`).
        lateral_friction: Coulomb friction of the ground and the soles.
        solver_iterations: the Newton solver's most iterations.
        noslip_iterations: MuJoCo's no-slip solver iterations after it (0: none).
        terrain: a :class:`zmpbench.terrain.Terrain` instead of the plane at z = 0.
        gui: open MuJoCo's passive viewer (needs a display); the numbers are the same.
        locked_joints: joint name -> angle [rad] of joints loaded as fixed joints at that angle
            (:mod:`.joint_lock`; ``servo.lock_upper_body``): no servo, one degree of freedom
            less each; they are read at that angle with zero velocity and torque.
    """

    def __init__(
        self,
        robot: Any,
        timestep: float = 1e-3,
        servo_model: str = "stiff",
        bandwidth: float = 500.0,
        sole: str = "pads",
        stiffness: float | None = None,
        damping: float | None = None,
        lateral_friction: float = 1.0,
        solver_iterations: int = 100,
        noslip_iterations: int = 10,
        terrain: Any = None,
        gui: bool = False,
        locked_joints: Mapping[str, float] | None = None,
    ) -> None:
        from zmpbench.robots import Robot
        from zmpbench.terrain.base import check_terrain

        if not isinstance(robot, Robot):
            raise ParameterError("robot", type(robot).__name__, "a zmpbench.robots.Robot")
        if servo_model not in SERVO_MODELS:
            raise ParameterError("servo_model", servo_model, f"one of {list(SERVO_MODELS)}")
        if sole not in SOLES:
            raise ParameterError("sole", sole, f"one of {list(SOLES)}")
        if (stiffness is None) != (damping is None):
            raise ParameterError("stiffness", stiffness, "set together with damping (or both None)")
        if stiffness is not None:
            stiffness = in_range("stiffness", stiffness, 0.0, 1e9, low_open=True,
                                 error=ParameterError)  # fmt: skip
            damping = in_range("damping", damping, 0.0, 1e7, error=ParameterError)
        check_terrain(terrain)
        self.locked = check_locked(locked_joints, robot)
        self.robot_model = robot
        self.timestep = positive("timestep", timestep, ParameterError)
        self.servo_model = servo_model
        self.bandwidth = positive("bandwidth", bandwidth, ParameterError)
        self.sole = sole
        friction = in_range("lateral_friction", lateral_friction, 0.0, 10.0, low_open=True,
                            error=ParameterError)  # fmt: skip
        iterations = integer("solver_iterations", solver_iterations, 1, 10000, ParameterError)
        noslip = integer("noslip_iterations", noslip_iterations, 0, 1000, ParameterError)
        self._lam = self.bandwidth if servo_model == "stiff" else WEBOTS_SERVO_P
        self.model = m = build_model(
            robot, timestep=self.timestep, bandwidth=self._lam, sole=sole, stiffness=stiffness, damping=damping,
            friction=friction, iterations=iterations, terrain=terrain, locked=self.locked,
            noslip_iterations=noslip,
        )  # fmt: skip
        self.data = mujoco.MjData(m)
        self.terrain = terrain
        self.joint_names = tuple(robot.joint_names)
        self.leg_joint_names = robot.leg_joint_names("R") + robot.leg_joint_names("L")
        # the servoed joints (all but the locked ones), in joint order: the columns of the
        # servo arrays below; the Measurement's joint arrays have every joint
        self._moving = tuple(n for n in self.joint_names if n not in self.locked)
        self._movable = np.array(
            [i for i, n in enumerate(self.joint_names) if n not in self.locked]
        )
        self._locked_q = np.array([self.locked.get(n, 0.0) for n in self.joint_names])
        self.max_torque = float(robot.max_torque)
        self.max_velocity = float(robot.max_velocity)
        self.total_mass = float(m.body_subtreemass[1])
        self._qadr = joint_qpos_address(m, self._moving)
        self._dadr = joint_dof_address(m, self._moving)
        nj = len(self._moving)
        for kind in (m.actuator, m.equality):
            if [kind(n).id for n in self._moving] != list(range(nj)):
                raise RuntimeError("servos are not in joint order")
        # the stiff servo feeds the target velocity forward: its lag 1 / lam (PyBullet's motor
        # with the target velocity and velocity gain 1; Webots' has no feed-forward)
        self._lead = 1.0 / self._lam if servo_model == "stiff" else 0.0
        self._sat = np.zeros(nj)  # +-1 while a servo saturates (its motor gives +-max torque)
        self._saturated = False
        self._tau = np.zeros(nj)
        self._nj = nj
        self._target, self._err = np.zeros(nj), np.zeros(nj)
        self._lo, self._hi = np.zeros(nj), np.zeros(nj)
        # the most one step can change a joint's velocity at the torque limit [rad/s], from the
        # joint's inertia with the other joints held, at the standing pose (set by reset_pose)
        self._dv_max = np.full(nj, np.inf)
        # views of the state (the joints follow the free joint, in joint order)
        if not (np.array_equal(self._qadr, 7 + np.arange(nj))
                and np.array_equal(self._dadr, 6 + np.arange(nj))):  # fmt: skip
            raise RuntimeError("hinge joints are not contiguous after the free joint")
        self._qpos = self.data.qpos[7 : 7 + nj]
        self._qvel = self.data.qvel[6 : 6 + nj]
        # views of the fixed-size arrays read at every step (an attribute of MjData is a new
        # array object at each access)
        d = self.data
        self._qpos_all, self._xpos, self._xipos = d.qpos, d.xpos, d.xipos
        self._subtree_com, self._xmat = d.subtree_com, d.xmat
        self._eq_col = m.eq_data[:, 0]
        self._mj_step = mujoco.mj_step
        self._kinematics, self._com_pos = mujoco.mj_kinematics, mujoco.mj_comPos
        self._eq_type = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        col = {n: i for i, n in enumerate(self._moving)}
        self._legs = np.array([col[n] for n in self.leg_joint_names], dtype=int)
        self._col = col
        self.root = 1  # the free body
        body = {m.body(i).name: i for i in range(m.nbody)}
        self._pad_bodies = np.array([body[n] for s in SIDES for n in robot.pad_links(s)])
        self._sole_bodies = np.array([body[robot.sole_link(s)] for s in SIDES])
        # geom -> foot (box sole); robot geoms allowed on the ground (feet)
        n_pads = len(self._pad_bodies)
        self._foot = np.full(m.ngeom, -1, dtype=int)
        allowed = {body[n] for s in SIDES for n in robot.foot_links(s)}
        self._allowed = np.zeros(m.ngeom, dtype=bool)
        self._ground = np.zeros(m.ngeom, dtype=bool)
        for g in range(m.ngeom):
            b = int(m.geom_bodyid[g])
            self._ground[g] = b == 0
            self._allowed[g] = b in allowed
            if m.geom(g).name.endswith("_box"):
                self._foot[g] = list(self._sole_bodies).index(b)
        if self._ground.any() and np.flatnonzero(self._ground).max() > np.argmin(self._ground):
            raise RuntimeError("ground geoms are not numbered before the robot's")
        self._names = [m.body(int(m.geom_bodyid[g])).name for g in range(m.ngeom)]
        self._illegal = ~self._allowed & ~self._ground  # a robot geom that is not a foot's
        if sole == "pads":  # the pads' touch sensors (mujoco_model), in pad order
            adr = [m.sensor(f"{m.body(int(b)).name}_touch").adr[0] for b in self._pad_bodies]
            if adr != list(range(n_pads)):
                raise RuntimeError("the pads' touch sensors are not first, in pad order")
            self._touch = self.data.sensordata[:n_pads]
            links = [n for s in SIDES for n in robot.foot_links(s)]
            adr = [m.sensor(f"{n}_found").adr[0] for n in links]
            if adr != list(range(n_pads, n_pads + len(links))):
                raise RuntimeError("the feet's contact sensors do not follow the pads' in order")
            self._found = self.data.sensordata[n_pads : n_pads + len(links)]
        # the sensors in the sole frame (box sole)
        poses = robot.link_poses(robot.standing_pose())
        self._sensor_xy = []
        for s in SIDES:
            inv = np.linalg.inv(poses[robot.sole_link(s)])
            self._sensor_xy.append(np.array([(inv @ poses[n])[:2, 3] for n in robot.pad_links(s)]))
        self._n_pads = n_pads
        self._q_target = np.zeros(nj)
        self._qd_target = np.zeros(nj)
        self._push: np.ndarray | None = None
        self.steps = 0
        self._viewer = None
        if boolean("gui", gui, ParameterError):
            from zmpbench.sim.display import require_gui

            require_gui()
            from mujoco import viewer

            self._viewer = viewer.launch_passive(m, self.data)

    @classmethod
    def from_settings(
        cls, settings: Any, robot: Any, terrain: Any = None, gui: bool = False,
        pose: Mapping[str, float] | None = None,
    ) -> MuJoCoWorld:  # fmt: skip
        """The world a walk with these :class:`~zmpbench.sim.settings.WalkSettings` runs in:
        the stiff servo's bandwidth is PyBullet's ``position_gain / (velocity_gain dt)``.
        ``pose``: the walk's initial joint angles (default the robot's standing pose), at which
        ``servo.lock_upper_body`` fixes the joints that are not the legs'."""
        from zmpbench.sim.settings import servo_gain

        sv, ct, dt = settings.servo, settings.contact, settings.timing.physics_dt
        if sv.model == "stiff" and sv.velocity_gain <= 0.0:
            raise ParameterError(
                "servo.velocity_gain", sv.velocity_gain, "> 0 on the mujoco engine"
            )
        return cls(
            robot, timestep=dt, servo_model=sv.model,
            bandwidth=servo_gain(settings) / (dt * sv.velocity_gain), sole=ct.sole,
            stiffness=ct.stiffness, damping=ct.damping, lateral_friction=ct.lateral_friction,
            solver_iterations=ct.solver_iterations, noslip_iterations=ct.noslip_iterations,
            terrain=terrain, gui=gui,
            locked_joints=upper_body_angles(robot, pose) if sv.lock_upper_body else None,
        )  # fmt: skip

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
        )  # the same placement as PyBullet's
        for n, angle in self.locked.items():
            if q[n] != angle:
                raise ParameterError(
                    f"joint_angles[{n!r}]", q[n], f"{angle!r}, the angle the joint is locked at"
                )
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[0:3] = base[:3, 3]
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(base[:3, :3]).reshape(9))
        d.qpos[3:7] = quat
        qv = np.array([q[n] for n in self._moving])
        d.qpos[self._qadr] = qv
        self._q_target = qv.copy()
        self._qd_target = np.zeros(len(qv))
        self._push = None
        self._sat[:] = 0.0
        self._saturated = False
        self._tau[:] = 0.0
        d.eq_active[:] = 1
        m.eq_data[:, 0] = qv
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)  # each joint's inertia with the others held: M's diagonal
        self._dv_max[:] = self.max_torque * self.timestep / full[self._dadr, self._dadr]
        self.steps = 0
        return base

    def apply_push(self, force: tuple[float, float, float]) -> None:
        self._push = np.asarray(force, dtype=float)

    def save_state(self) -> dict[str, Any]:
        """A copy of ``MjData`` (``mj_copyData``), of the servo targets in the model's equality
        data, and of this class's servo state (targets, saturation, torques, pending push)."""
        data = mujoco.MjData(self.model)
        mujoco.mj_copyData(data, self.model, self.data)
        py = {k: copy.deepcopy(getattr(self, k)) for k in _SERVO_STATE}
        return {"owner": id(self), "data": data, "eq_data": self.model.eq_data.copy(), **py}

    def restore_state(self, token: Any) -> None:
        if not (isinstance(token, dict) and token.get("owner") == id(self)):
            raise ParameterError("token", token, "a token of save_state() on this world")
        mujoco.mj_copyData(self.data, self.model, token["data"])  # in place: views stay valid
        self.model.eq_data[...] = token["eq_data"]
        for k in _SERVO_STATE:
            value = token[k]
            current = getattr(self, k)
            if isinstance(current, np.ndarray) and isinstance(value, np.ndarray):
                current[...] = value  # in place, as the step's local aliases expect
            else:
                setattr(self, k, copy.deepcopy(value))

    def close(self) -> None:
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # -- extras for figures and tests ------------------------------------------------------------
    def base_pose(self) -> np.ndarray:
        """World pose (4x4) of the pelvis link frame."""
        t = np.eye(4)
        t[:3, :3] = self.data.xmat[self.root].reshape(3, 3)
        t[:3, 3] = self.data.xpos[self.root]
        return t
