"""The open-loop walking controller: plan -> CoM and feet -> whole-leg joint targets.

Seed paper, Sec. III (Figs. 5-6). Each step of a :class:`~zmpbench.plan.FootstepPlan` is planned in
its trajectory frame T (:func:`zmpbench.frames.trajectory_frame`, origin at the support foot, z
against gravity) and placed in the world through T:

1. **ZMP reference** of the plan, sampled at the generator's period ``generator_dt`` (paper: 50 ms).
2. **CoM, per step in T.** Segment ``j`` of the walk (the initial rest, DSP 0 and SSP 0 for
   ``j = 0``; DSP ``j`` and SSP ``j`` after that; the final DSP and rest last) uses
   ``T_j = trajectory_frame(support foot of swing j)`` (for the last segment, the last landed
   foot). The whole reference is expressed in ``T_j`` and handed to the generator (looked up by
   name in the registry); the samples of segment ``j`` are placed in the world through ``T_j``,
   the CoM height being ``H`` above T's origin along its z. Generators see only T coordinates.
3. **Interpolation to the physics rate.** The CoM samples are joined by a cubic spline
   (``scipy.interpolate.CubicSpline`` with zero end velocities: the robot starts and ends at
   rest) evaluated at the IK rate.
4. **Feet.** A foot rests at its footstep; during single support ``j`` the swing foot follows
   :mod:`zmpbench.sim.swing` (raised cosine, swing height ``swing_height``), computed in ``T_j``.
5. **Pelvis from the CoM** (``pelvis_mode="fixed_offset"``, the paper's Fig. 6 chart): the CoM
   offset in the pelvis frame is taken from forward kinematics of the initial pose, and the
   pelvis is put at ``com_target - R_pelvis @ offset`` with a constant orientation (the initial
   pose's tilt, turned by the feet's mean heading). ``pelvis_mode="com_feedback"`` (a better
   scheme, stated here) corrects that offset at every generator sample by two fixed-point
   iterations on the model's whole-body CoM (``kinematics.whole_body_com``) so that the
   kinematic CoM of the commanded pose equals the target, swing leg included; the correction is
   spline-interpolated between samples.
6. **Whole-leg IK** (``kinematics.leg_ik``, closed form) every ``ik_dt`` seconds; the joint angles
   are joined by a cubic spline, whose values and derivatives are the position and velocity
   targets of PyBullet's position servos at every physics step. With ``ik_dt = physics_dt`` the
   IK runs at every physics step; the default 5 ms knots differ from it by < 1e-5 rad (tested; the largest at lift-off, where
   the raised cosine starts with a step in acceleration).

On uneven terrain (``terrain=``, :mod:`zmpbench.terrain`) three things change, and on flat ground
none of them does anything:

* **CoM height** (:func:`~zmpbench.sim.com_height.com_height_schedule`): constant above a level
  between the two feet in double support, blended to the next level in single support, with a
  lift on swings up and down; :mod:`zmpbench.sim.com_height` gives the rule and its reasons. Its
  effect on the ZMP is measured by :meth:`WalkingController.vertical_zmp_error`.
* **Swing foot, swing up (heel-off, early rise), swing down**: :mod:`zmpbench.sim.feet` gives
  each rule with its measured reasons (:class:`~zmpbench.sim.feet.FeetPlanning`, which this
  controller extends).
* **Fig. 6 chart** (:meth:`WalkingController.initial_state_fk`): the step's initial swing foot and
  CoM from forward kinematics of the commanded legs, in the support foot's F frame, rotated into T.

A target the IK cannot reach stops the plan at that time (:attr:`WalkingController.ik_error`),
it does not raise: the walk is simulated up to it and reports it.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from zmpbench.checks import positive
from zmpbench.errors import ParameterError
from zmpbench.frames import Frame, trajectory_frame
from zmpbench.lipm import LIPM
from zmpbench.plan import FootstepPlan
from zmpbench.reference import zmp_reference
from zmpbench.registry import get_generator
from zmpbench.robots import Robot, get_robot
from zmpbench.sim.com_height import (
    DEFAULT_COM_RISE_FRACTION,
    com_height_schedule,
    walking_com_height,
)
from zmpbench.sim.controller_checks import (
    check_generator_params,
    check_pose,
    check_robot,
    check_walk_size,
)
from zmpbench.sim.feet import FeetPlanning, rpy_matrices
from zmpbench.sim.generated import chosen_plan, planned_height_zmp_error
from zmpbench.sim.leg_targets import SIDES, IKFailure, LegTargets  # noqa: F401  (re-exported)
from zmpbench.sim.settings import (
    WalkSettings,
    with_options,
)
from zmpbench.sim.step_frames import reference_in_frame, trajectory_to_world
from zmpbench.terrain.base import check_terrain
from zmpbench.trajectory import Trajectory


class WalkingController(LegTargets, FeetPlanning):
    """Plans the whole walk once ("plan once, then read the plan") and serves joint targets;
    with ``feedback.mode = "replan"`` the control loop (:mod:`zmpbench.sim.loop`) re-plans the
    CoM from the measured state and solves the IK online from :attr:`knot_feet`.

    Args:
        plan: the footstep plan (world frame).
        generator: registered generator name.
        generator_params: its parameters (see the generator's ``Params``).
        settings: the walk's :class:`~zmpbench.sim.settings.WalkSettings` (timing, swing, CoM
            height, the reference shape, per-step planning, the robot; the rest is the loop's).
        robot: the :class:`~zmpbench.robots.Robot` (default: ``settings.robot``).
        terrain: the :class:`~zmpbench.terrain.Terrain` walked on (for the swing clearance);
            None: the plan's footsteps only.
        initial_pose: standing joint angles [rad] (default: the robot's standing pose); the legs
            are re-solved by IK, the other joints keep these angles.
        **flat: settings by their flat names of earlier versions (``swing_height=0.03``,
            :data:`~zmpbench.sim.settings.FLAT_NAMES`), applied over ``settings``.
    """

    def __init__(
        self,
        plan: FootstepPlan,
        generator: str,
        generator_params: Mapping[str, Any] | None = None,
        settings: WalkSettings | None = None,
        *,
        robot: Any = None,
        terrain: Any = None,
        initial_pose: Mapping[str, float] | None = None,
        **flat: Any,
    ) -> None:
        if not isinstance(plan, FootstepPlan):
            raise ParameterError("plan", type(plan).__name__, "a FootstepPlan")
        self.settings = settings = with_options(settings, flat)
        check_walk_size(plan, settings)
        check_terrain(terrain)
        self.robot = get_robot(settings.robot) if robot is None else check_robot(robot)
        if not isinstance(generator, str):
            raise ParameterError("generator", generator, "a registered generator name (str)")
        generator_params = check_generator_params(generator_params)
        initial_pose = check_pose(initial_pose, self.robot)
        tm, sw, ch = settings.timing, settings.swing, settings.com_height
        self.physics_dt = tm.physics_dt
        self.generator_dt = tm.generator_dt
        self.ik_dt = tm.ik_dt
        self.ik_every = tm.ik_every
        self.swing_height = sw.height
        self.pelvis_mode = ch.pelvis_mode
        self.plan_per_step = settings.plan_per_step
        #: ``feedback.ik_limits == "clamp"``: leg targets held within the leg's limits
        #: (:meth:`~zmpbench.robots.Robot.leg_ik_clamped`) instead of an IK stop; the plan-ahead
        #: knots clamped are counted in :attr:`ik_clamped_knots`, each solve's in
        #: :attr:`last_clamped` (the online targets count theirs).
        self.ik_clamp = settings.feedback.ik_limits == "clamp"
        self.ik_clamped_knots = 0
        self.last_clamped = False
        if self.ik_clamp and type(self.robot).leg_ik_clamped is Robot.leg_ik_clamped:
            raise ParameterError(
                "feedback.ik_limits", "clamp",
                f"'stop': robot {self.robot.name!r} has no clamped leg IK (leg_ik_clamped)",
            )  # fmt: skip
        self.terrain = terrain
        self.com_rise_fraction = ch.rise_fraction
        self.swing_window = sw.window
        self.com_blend_share = ch.blend_share
        self.swing_toe_peak = sw.toe_peak
        self.swing_toe_pitch = math.radians(sw.toe_pitch_deg)
        self.swing_toe_end = sw.toe_end
        self.heel_off_share = sw.heel_off_share
        self.swing_rise_end = sw.rise_end
        self.swing_up_com_lift = ch.swing_up_lift
        self.swing_down_com_lift = ch.swing_down_lift
        #: The heel-off's pivot: the front sensor pads' line, ahead of the sole centre [m].
        self.toe_pivot = self.robot.sole.pad_offsets[0][0]
        self.sole_ahead = self.robot.sole.centre_ahead
        self.initial_pose = dict(
            self.robot.standing_pose() if initial_pose is None else initial_pose
        )
        h0, self.com_offset, self.pelvis_tilt = self.robot.walking_com_height(self.initial_pose)
        error = settings.disturbances.com_model_error_m
        if any(error):  # model mismatch: the pelvis placed for a CoM that is not there
            self.com_offset = self.com_offset + np.asarray(error, dtype=float)
        self.com_height = h0 if ch.height is None else ch.height
        self.model = LIPM(self.com_height)
        self.generator_name = generator
        self.generator = get_generator(generator, **dict(generator_params or {}))

        self.reference = zmp_reference(plan, self.generator_dt, settings.reference_shape)
        #: What the generator plans from, also when re-planning: the given plan's reference
        #: (for a generator that chooses footsteps, ``reference`` becomes its footsteps').
        self.generator_reference = self.reference
        self.plan: FootstepPlan = self.reference.plan  # DSPs possibly grown for the shape
        self.phase_times = self.plan.phase_times()
        self._check_heel_off()
        t0 = time.perf_counter()
        self._generate()
        self.generation_time = time.perf_counter() - t0
        t0 = time.perf_counter()
        self._joint_targets()
        self.ik_time = time.perf_counter() - t0

    # -- segments and frames ---------------------------------------------------------------------
    def segment_frames(self) -> list[tuple[float, float, Frame]]:
        """(start, end, T) of each planning segment [s] (module docstring, step 2)."""
        cached = getattr(self, "_segments", None)
        if cached is not None:
            return list(cached)
        b = self.phase_times
        fs = self.plan.footsteps
        n = self.plan.n_swings
        out = []
        start = 0.0
        for j in range(n):
            end = float(b[2 * j + 3])  # end of SSP j
            out.append((start, end, trajectory_frame(fs[j + 1])))
            start = end
        out.append((start, float(b[-1]) + 1.0, trajectory_frame(fs[n + 1] if n > 0 else fs[1])))
        if not self.plan_per_step or self.generator.capabilities.chooses_footsteps:
            first = out[0][2]
            out = [(a, e, first) for a, e, _ in out]
        self._segments = tuple(out)  # the plan and plan_per_step are fixed after __init__
        return out

    def _generate(self) -> None:
        caps = self.generator.capabilities
        cache: dict[bytes, Trajectory] = {}
        if caps.chooses_footsteps:  # one run in the first T frame; its footsteps are the plan
            frame = self.segment_frames()[0][2]
            local = self.generator.generate(reference_in_frame(self.reference, frame), self.model)
            self.plan = chosen_plan(self.plan, local, frame)
            self.reference = zmp_reference(self.plan, self.generator_dt, self.reference.shape)
            self._segments = None  # the segment frames of the chosen footsteps (all this one)
            self.__dict__.pop("_swing_shapes", None)
            cache[frame.matrix.tobytes()] = trajectory_to_world(local, frame, self.reference)
        ref = self.reference
        times = ref.times
        com = np.empty((len(ref), 2))
        vel, acc, jerk, zmp = (np.empty_like(com) for _ in range(4))
        com_z = np.empty(len(ref))
        self.step_trajectories: list[Trajectory] = []
        for start, end, frame in self.segment_frames():
            key = frame.matrix.tobytes()
            if key not in cache:
                local = self.generator.generate(reference_in_frame(ref, frame), self.model)
                cache[key] = trajectory_to_world(local, frame, ref)
            tw = cache[key]
            self.step_trajectories.append(tw)
            m = (times >= start - 1e-9) & (times < end - 1e-9)
            com[m], vel[m], acc[m] = tw.com[m], tw.com_velocity[m], tw.com_acceleration[m]
            jerk[m], zmp[m] = tw.com_jerk[m], tw.zmp[m]
            if caps.varies_height:  # the generator's height above this segment's T origin
                com_z[m] = frame.origin[2] + tw.com_height[m]
        if not caps.varies_height:
            com_z[:] = self.com_height + com_height_schedule(
                self.plan, times, self.com_rise_fraction, self.com_blend_share,
                self.swing_up_com_lift, self.swing_down_com_lift,
            )  # fmt: skip
        first = self.step_trajectories[0]
        self.trajectory = dataclasses.replace(
            first,
            com=com,
            com_velocity=vel,
            com_acceleration=acc,
            com_jerk=jerk,
            zmp=zmp,
            setup_time=sum(t.setup_time for t in cache.values()),
            compute_time=sum(t.compute_time for t in cache.values()),
            com_height=com_z.copy() if caps.varies_height else None,
            footsteps=self.plan.footsteps if caps.chooses_footsteps else None,
        )
        self.com_samples = np.column_stack([com, com_z])
        self.com_spline = CubicSpline(times, self.com_samples, bc_type="clamped", axis=0)

    def sole_pose(self, foot: str, t: float) -> np.ndarray:
        """The commanded sole-centre pose (4x4, world) of ``foot`` at time ``t`` [s]."""
        pos, rot = self.foot_pose_at(foot, t)  # = feet_poses(np.array([t]))[foot], bit for bit
        out = np.eye(4)
        out[:3, :3], out[:3, 3] = rot[0], pos[0]
        return out

    # -- the terrain's effects ------------------------------------------------------------------
    def vertical_zmp_error(self, t: np.ndarray, gravity: float | None = None) -> np.ndarray:
        """ZMP shift [m] (n, 2) that the CoM's vertical motion causes, at times ``t`` [s].

        The generator plans with the LIPM, ``p = x - H x'' / g`` in T's horizontal plane. With the
        CoM target's vertical motion (:func:`com_height_schedule`), the point-mass ZMP in the same
        plane is ``p_full = x - (z - z_T) x'' / (z'' + g)``, ``z_T`` the height of the segment's
        T origin (the support foot). Returns ``p_full - p`` (world xy), from the CoM spline's
        derivatives. Zero on flat ground.

        For a generator that plans the height (``varies_height``) it is instead the exact ZMP of
        the commanded CoM minus the generator's own model ZMP
        (:func:`zmpbench.sim.generated.planned_height_zmp_error`).
        """
        g = self.model.gravity if gravity is None else positive("gravity", gravity)
        t = np.asarray(t, dtype=float)
        tt = np.clip(t, 0.0, float(self.reference.times[-1]))
        c, a = self.com_spline(tt), self.com_spline(tt, 2)
        if self.generator.capabilities.varies_height:
            ts = self.reference.times
            z = np.column_stack([self.com_spline(ts)[:, 2], np.zeros(ts.size),
                                 self.com_spline(ts, 2)[:, 2]])  # fmt: skip
            return planned_height_zmp_error(tt, z, self.trajectory, g)
        z_t = np.zeros(t.size)
        for start, end, frame in self.segment_frames():
            z_t[(tt >= start - 1e-9) & (tt < end - 1e-9)] = frame.origin[2]
        lipm = -self.com_height * a[:, :2] / g
        full = -((c[:, 2] - z_t) / (a[:, 2] + g))[:, None] * a[:, :2]
        return full - lipm

    def initial_state_fk(self, j: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fig. 6 chart: swing j's initial swing-foot pose and CoM by forward kinematics in F,
        rotated into T.

        At swing ``j``'s lift-off the commanded leg angles give, by :func:`kinematics.leg_fk`,
        both sole frames relative to the pelvis; the swing sole centre and the whole-body CoM
        (:func:`kinematics.whole_body_com`) are expressed in the support foot's frame F (the
        commanded sole pose, tilted with the terrain) and rotated into T (gravity-aligned,
        same origin). Returns ``(swing_position_T (3,), swing_rotation_T (3, 3), com_T (3,))``
        [m]. The commanded lift-off pose in T (the plan's footstep; for a swing up, that footstep
        pitched heel-up about its front pads) is what the swing trajectory starts from; the two
        agree to the IK's precision (tested).
        """
        from zmpbench.frames import foot_frame

        n = self.plan.n_swings
        if not 0 <= j < n:
            raise ParameterError("j", j, f"a swing index in [0, {n - 1}]")
        fs = self.plan.footsteps
        support, moving = fs[j + 1], fs[j + 2]
        t_lift = float(self.phase_times[2 * j + 2])
        k = int(round(t_lift / self.ik_dt))
        if k >= len(self.knot_q):
            raise ParameterError(
                "j", j, "a swing whose lift-off the plan reaches (IK failed before)"
            )
        q = self.knot_q[k]
        legs = {"right": q[:6], "left": q[6:]}
        ahead = np.eye(4)
        ahead[0, 3] = self.sole_ahead

        def sole_centre(foot: str) -> np.ndarray:
            return self.robot.leg_fk(SIDES[foot], legs[foot]) @ ahead

        s_sup = sole_centre(support.foot)
        s_sw = sole_centre(moving.foot)
        f_frame = foot_frame(support)
        frame_t = self.segment_frames()[j][2]
        in_f = np.linalg.inv(s_sup) @ s_sw  # swing sole in F
        t_from_f = frame_t.inverse().compose(f_frame).matrix  # F -> T
        swing_t = t_from_f @ in_f
        pose = dict(self.initial_pose)
        pose.update(dict(zip(self.leg_joint_names, q, strict=True)))
        com_pelvis = np.append(self.robot.whole_body_com(pose), 1.0)
        com_t = t_from_f @ (np.linalg.inv(s_sup) @ com_pelvis)
        return swing_t[:3, 3], swing_t[:3, :3], com_t[:3]

    # -- what the simulation reads ------------------------------------------------------------
    @property
    def leg_joint_names(self) -> tuple[str, ...]:
        """The 12 leg joints in the column order of :meth:`leg_targets`: right leg, then left."""
        return self.robot.leg_joint_names("R") + self.robot.leg_joint_names("L")

    def leg_targets(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Leg joint position [rad] and velocity [rad/s] targets (n, 12) at times ``t`` [s]."""
        if self._q_spline is None:
            raise ParameterError("plan", "unreachable at t = 0", "an initial pose the legs reach")
        tt = np.clip(np.asarray(t, dtype=float), 0.0, self.end_time)
        return self._q_spline(tt), self._q_spline(tt, 1)

    def initial_joint_angles(self) -> dict[str, float]:
        """All joint angles [rad] at t = 0: the legs from IK, the rest from ``initial_pose``."""
        q0, _ = self.leg_targets(np.array([0.0]))
        out = dict(self.initial_pose)
        out.update(dict(zip(self.leg_joint_names, q0[0], strict=True)))
        return out

    def initial_base(self) -> tuple[float, float, float]:
        """Pelvis (x, y) [m] and yaw [rad] at t = 0."""
        p = self.knot_pelvis[0]
        r = self.knot_pelvis_rot[0]
        return float(p[0]), float(p[1]), math.atan2(r[1, 0], r[0, 0])


__all__ = [
    "DEFAULT_COM_RISE_FRACTION",
    "IKFailure",
    "WalkingController",
    "check_walk_size",
    "com_height_schedule",
    "reference_in_frame",
    "rpy_matrices",
    "trajectory_to_world",
    "walking_com_height",
]
