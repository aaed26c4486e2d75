"""Simulate a walk: :func:`simulate_walk` -> :class:`WalkResult`.

:func:`simulate_walk` builds the walking controller (:class:`~zmpbench.sim.controller.
WalkingController`: the plan, computed once), the engine's world
(:class:`~zmpbench.sim.pybullet_world.PyBulletWorld`), the estimator and the stabilizer from one
:class:`~zmpbench.sim.settings.WalkSettings`, and runs the control loop
(:func:`zmpbench.sim.loop.run_loop`), which records after every physics step:

* the sensor ZMP (xy, world): ``sum f_i p_i / sum f_i`` over the eight force sensors in contact;
* the whole-body CoM (xyz, world) of the simulated body;
* the joint angles [rad] and applied motor torques [N m];
* each foot's contact state (any of its pads loaded) and the eight pad forces [N];
* the sole frames' positions (for the distance walked).

A fall ends the walk; it is recorded with its time and reason, and everything up to it is kept:
the pelvis below ``fall.min_height_ratio`` of its initial height, its tilt above
``fall.max_tilt_deg``, or any link other than the feet touching the ground. An IK failure stops
the walk at its time and is reported the same way (``fall_reason`` starting with ``"ik"``,
``fell`` False). Runs are deterministic: same plan, generator and settings give identical arrays
(the seed only drives the optional sensor noise). Every result records its settings and the
versions of the engine and the libraries (:attr:`WalkResult.versions`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from contextlib import ExitStack
from typing import Any

import numpy as np

from zmpbench.checks import boolean, positive
from zmpbench.errors import ParameterError
from zmpbench.plan import FootstepPlan
from zmpbench.reference import zmp_reference
from zmpbench.sim.controller import WalkingController
from zmpbench.sim.engines import make_world
from zmpbench.sim.estimation import make_estimator
from zmpbench.sim.loop import run_loop
from zmpbench.sim.payload import simulated_robot
from zmpbench.sim.settings import (
    DEFAULT_SERVO_BANDWIDTH,
    FallCriteria,
    Push,
    WalkSettings,
    with_options,
)
from zmpbench.sim.stabilizer import get_stabilizer
from zmpbench.sim.walk_result import FEET, WalkResult, versions  # noqa: F401  (re-exported)
from zmpbench.terrain.mismatch import mismatched_terrain


def simulate_walk(
    plan: FootstepPlan,
    generator_name: str,
    generator_params: Mapping[str, Any] | None = None,
    settings: WalkSettings | None = None,
    *,
    terrain: Any = None,
    robot: Any = None,
    initial_pose: Mapping[str, float] | None = None,
    fall: FallCriteria | None = None,
    controller_options: Mapping[str, Any] | None = None,
    on_step: Callable[[float, Any], None] | None = None,
    gui: bool = False,
    video: Any = None,
    **flat: Any,
) -> WalkResult:
    """Walk ``plan`` with the CoM of generator ``generator_name`` on the simulated robot.

    Args:
        plan: footstep plan in the world frame (flat ground: z = 0).
        generator_name, generator_params: a registered generator and its parameters.
        settings: every setting of the walk (:class:`~zmpbench.sim.settings.WalkSettings`;
            default: the paper's walk, open loop, HOAP-2 in PyBullet at 1 kHz).
        terrain: a :class:`zmpbench.terrain.Terrain` built in the world instead of the plane; the
            plan's footsteps should lie on it (:func:`zmpbench.terrain.footsteps.terrain_plan`).
        robot: a :class:`~zmpbench.robots.Robot` instance instead of ``settings.robot``'s.
        initial_pose: the standing pose (default: the robot's).
        fall: the fall criteria (same as ``settings.fall``).
        controller_options: settings by their flat names (as ``**flat``), kept for old callers.
        on_step: called as ``on_step(t, world)`` after every physics step (e.g. to render
            snapshots); it must not change the world.
        gui: watch the walk in PyBullet's window (needs a display); the numbers are the same as
            headless. Whether the window can be opened is checked first in a child process
            (:func:`zmpbench.sim.display.require_gui`): without a usable display this raises
            :class:`~zmpbench.errors.DisplayError` instead of ending the interpreter.
        video: record a video of the walk: a file path (``.mp4`` or ``.gif``) or a
            :class:`~zmpbench.sim.video.VideoSpec` (1280 x 720, 30 frames per simulated second,
            a side camera following the robot, the ZMP and support polygon drawn on it). It is
            rendered in other processes from states captured between physics steps: the
            numbers are the same as without.
        **flat: settings by their flat names of earlier versions (``swing_height=0.03``,
            ``solver_iterations=50``, ``pushes=[...]``: :data:`~zmpbench.sim.settings.FLAT_NAMES`)
            or dotted paths are not allowed here (use ``settings.replace``); an unknown name is a
            :class:`ParameterError`.

    Raises:
        ParameterError (or a subclass: PlanError, TerrainError, DisplayError, ...): a bad
            argument or setting, named, before anything is planned or simulated; a plan longer
            than the caps of :func:`~zmpbench.sim.controller_checks.check_walk_size`.
    """
    t_start = time.perf_counter()
    if controller_options is not None and not isinstance(controller_options, Mapping):
        raise ParameterError(
            "controller_options", controller_options, "a mapping of settings by flat name"
        )
    options = {**dict(controller_options or {}), **flat}
    settings = with_options(settings, options, "controller_options[{name}]")
    if fall is not None:
        settings = settings.replace(fall=fall)
    if on_step is not None and not callable(on_step):
        raise ParameterError("on_step", on_step, "a callable on_step(t, world), or None")
    if boolean("gui", gui, ParameterError):
        from zmpbench.sim.display import require_gui

        require_gui()
    spec = None
    if video is not None:
        from zmpbench.sim.video import video_spec

        spec = video_spec(video)
    stabilizer = get_stabilizer(settings.feedback.stabilizer)
    rng = np.random.default_rng(settings.disturbances.seed)
    ctrl = WalkingController(
        plan, generator_name, generator_params, settings, robot=robot, terrain=terrain,
        initial_pose=initial_pose,
    )  # fmt: skip
    robot = ctrl.robot
    stabilizer.bind(ctrl.com_height, ctrl.model.gravity)
    impulses = tuple(i.to_push(ctrl.plan, settings.timing.physics_dt)
                     for i in settings.disturbances.impulses)  # fmt: skip
    tm = settings.timing
    dt = tm.physics_dt
    end = ctrl.end_time if tm.max_time is None else min(ctrl.end_time, tm.max_time)
    n = int(math.floor(end / dt + 1e-9))
    fine = zmp_reference(ctrl.plan, dt, ctrl.reference.shape)
    dist = settings.disturbances
    world_terrain = mismatched_terrain(
        terrain, dist.terrain_step_m, dist.terrain_slope_deg, dist.terrain_error_x_m
    )  # the terrain the planner does not know; the controller keeps ``terrain``
    t_sim0 = time.perf_counter()
    with ExitStack() as stack:
        recorder = None
        if spec is not None:
            from zmpbench.sim.video import VideoRecorder, with_title

            title = getattr(terrain, "name", None) or "flat"
            recorder = stack.enter_context(
                VideoRecorder(
                    with_title(spec, title), robot, world_terrain, ctrl.plan, generator_name, end
                )  # fmt: skip
            )
            on_step = recorder.chain(on_step)
        heavy = stack.enter_context(simulated_robot(robot, dist))
        world = stack.enter_context(
            make_world(settings, heavy, world_terrain, gui, pose=ctrl.initial_pose)
        )
        z0_ground = float(np.mean([f.position[2] for f in ctrl.plan.footsteps[:2]]))
        world.reset_pose(
            ctrl.initial_joint_angles(), base_pose=ctrl.initial_base(), ground_height=z0_ground
        )
        if tm.settle_time > 0:
            world.step(int(round(tm.settle_time / dt)))
        estimator = make_estimator(
            settings.feedback.estimator, robot, ctrl, world.joint_names,
            settings.feedback.velocity_filter,
        )  # fmt: skip
        rec = run_loop(
            ctrl, world, settings, n, estimator, stabilizer, rng, terrain=world_terrain,
            on_step=on_step, ground_height=z0_ground,
            pushes=settings.disturbances.pushes + impulses,
        )  # fmt: skip
        world_joint_names = tuple(world.joint_names)
        if recorder is not None:
            recorder.finish()  # the frames still being rendered
    t_sim = time.perf_counter() - t_sim0
    t_fall, reason = rec.time_of_fall, rec.fall_reason
    if not rec.fell and reason is None and ctrl.ik_error is not None:
        t_fall = ctrl.ik_error.time
        reason = f"ik: {ctrl.ik_error.message}"
    k_done = rec.steps_done
    sl = slice(0, k_done)
    fields = ("times", "zmp", "com", "com_target", "joint_angles", "joint_torques", "contact",
              "pad_forces", "sole_positions", "pad_positions")  # fmt: skip
    arrays = [getattr(rec, f)[sl] for f in fields]
    for a in arrays:
        a.setflags(write=False)
    times_r, zmp_r, com_r, com_t_r, qa_r, tau_r, contact_r, pad_r, soles_r, pads_p = arrays
    t_end = float(times_r[-1]) if times_r.size else 0.0
    b = ctrl.plan.phase_times()
    landings = np.array([b[2 * j + 3] for j in range(ctrl.plan.n_swings)])
    steps = int(np.sum(landings <= t_end + 1e-9))
    distance = 0.0
    if times_r.size:
        mid0 = soles_r[0].mean(axis=0)[:2]
        mid1 = soles_r[-1].mean(axis=0)[:2]
        distance = float(np.linalg.norm(mid1 - mid0))
    completed = (
        (not rec.fell) and reason is None and ctrl.ik_error is None and k_done == n
        and tm.max_time is None
    )  # fmt: skip
    return WalkResult(
        times=times_r,
        zmp=zmp_r,
        com=com_r,
        com_target=com_t_r,
        joint_names=world_joint_names,
        joint_angles=qa_r,
        joint_torques=tau_r,
        contact=contact_r,
        pad_forces=pad_r,
        sole_positions=soles_r,
        trajectory=ctrl.trajectory,
        reference_fine=fine,
        plan=ctrl.plan,
        generator=generator_name,
        generator_params=dict(ctrl.trajectory.params),
        com_height=ctrl.com_height,
        generator_dt=ctrl.generator_dt,
        physics_dt=dt,
        ik_dt=ctrl.ik_dt,
        swing_height=ctrl.swing_height,
        fell=rec.fell,
        time_of_fall=t_fall,
        fall_reason=reason,
        completed=completed,
        steps_completed=steps,
        distance_m=distance,
        wall_time_s=time.perf_counter() - t_start,
        timings={"generation": ctrl.generation_time, "ik": ctrl.ik_time, "simulation": t_sim},
        seed=settings.disturbances.seed,
        settings=settings,
        terrain=terrain,
        vertical_zmp_error=_frozen(ctrl.vertical_zmp_error(times_r)),
        versions=versions(settings.engine),
        replans=rec.replans,
        pad_positions=pads_p,
        ik_clamped_knots=rec.ik_clamped_knots,
    )


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


#: The paper's walk (Sec. IV): step length [m], step duration [s], generator period [s].
PAPER_STEP_LENGTH_M = 0.1
PAPER_STEP_DURATION_S = 1.5
PAPER_GENERATOR_DT_S = 0.05
#: Step width used here: the hip spacing of the model (2 x 0.039 m).
PAPER_STEP_WIDTH_M = 0.078


def paper_plan(
    com_height: float | None = None,
    n_steps: int = 10,
    step_width: float = PAPER_STEP_WIDTH_M,
    max_jerk: float = 20.0,
    max_com_speed: float = 0.2,
) -> FootstepPlan:
    """The seed paper's simulated walk (Sec. IV): ``n_steps`` straight steps of 0.1 m in 1.5 s.

    The double supports come from the jerk bound (Eqs. 9-12,
    :meth:`FootstepPlan.with_dsp_from_jerk_bound` with 20 m/s^3 and 0.2 m/s) at the CoM height
    ``com_height`` [m] (default: the robot's walking CoM height, not the paper's 0.313 m, which this
    model cannot reach). The step width is the hip spacing, 0.078 m. A closing step brings the feet
    together at the end (``straight_walk``), so the plan has ``n_steps + 1`` swings.
    """
    from zmpbench.sim.controller import walking_com_height

    h = walking_com_height()[0] if com_height is None else positive("com_height", com_height)
    base = FootstepPlan.straight_walk(
        n_steps, PAPER_STEP_LENGTH_M, step_width, PAPER_STEP_DURATION_S
    )
    return base.with_dsp_from_jerk_bound(max_jerk, max_com_speed, h)


__all__ = [
    "DEFAULT_SERVO_BANDWIDTH",
    "FallCriteria",
    "PAPER_GENERATOR_DT_S",
    "PAPER_STEP_DURATION_S",
    "PAPER_STEP_LENGTH_M",
    "PAPER_STEP_WIDTH_M",
    "Push",
    "WalkResult",
    "WalkSettings",
    "paper_plan",
    "simulate_walk",
    "versions",
]
