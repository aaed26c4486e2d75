"""Simulate a walk of the PyBullet HOAP-2: :func:`simulate_walk` -> :class:`WalkResult`.

The controller (:class:`~zmpbench.sim.controller.WalkingController`) plans the whole walk ahead;
this module runs PyBullet (``p.DIRECT``, its own client, fixed step ``physics_dt``) and records
after every physics step:

* the sensor ZMP (xy, world): ``sum f_i p_i / sum f_i`` over the eight emulated force sensors
  in contact (:mod:`zmpbench.robots.hoap2.sensors`), read from one ``getContactPoints`` call;
* the whole-body CoM (xyz, world): mass-weighted link CoMs from ``getLinkStates``;
* the 25 joint angles [rad] and applied motor torques [N m];
* each foot's contact state (any of its pads loaded) and the eight pad forces [N];
* the sole frames' positions (for the distance walked).

A fall ends the walk; it is recorded with its time and reason, and everything up to it is kept:
the pelvis below ``min_height_ratio`` of its initial height, its tilt above ``max_tilt_deg``, or
any link other than the feet (sole plate and sensor pads) touching the ground. An IK failure of
the plan stops the walk at its time and is reported the same way (``fall_reason`` starting with
``"ik"``, ``fell`` False). Runs are deterministic: same plan, parameters and seed give identical
arrays (the seed only drives the optional sensor noise).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as p

from zmpbench.checks import finite_vector, in_range, non_negative, positive
from zmpbench.errors import ParameterError
from zmpbench.plan import FootstepPlan
from zmpbench.reference import ZmpReference, zmp_reference
from zmpbench.robots.hoap2.params import JOINT_NAMES, SENSOR_NAMES
from zmpbench.robots.hoap2.sensors import CONTACT_THRESHOLD_N
from zmpbench.robots.hoap2.world import HoapWorld
from zmpbench.sim.controller import WalkingController
from zmpbench.trajectory import Trajectory

FEET = ("left", "right")
#: Default servo bandwidth [1/s]: PyBullet position gain = bandwidth * physics_dt.
DEFAULT_SERVO_BANDWIDTH = 500.0
_SIDE = {"left": "L", "right": "R"}


@dataclass(frozen=True)
class FallCriteria:
    """When the walk counts as a fall.

    Attributes:
        min_height_ratio: fall if the pelvis drops below this fraction of its initial height.
        max_tilt_deg: fall if the pelvis z axis tilts more than this from the vertical [deg].
        foot_contacts_only: fall if any link other than the feet touches the ground.
    """

    min_height_ratio: float = 0.6
    max_tilt_deg: float = 30.0
    foot_contacts_only: bool = True

    def __post_init__(self) -> None:
        in_range("min_height_ratio", self.min_height_ratio, 0.0, 1.0, low_open=True, high_open=True,
                 error=ParameterError)  # fmt: skip
        in_range("max_tilt_deg", self.max_tilt_deg, 0.0, 90.0, low_open=True, error=ParameterError)


@dataclass(frozen=True)
class Push:
    """An external force on the pelvis (world frame), e.g. to test fall detection.

    Attributes:
        start: when it starts [s]. duration: how long [s]. force: (fx, fy, fz) [N].
    """

    start: float
    duration: float
    force: tuple[float, float, float]

    def __post_init__(self) -> None:
        non_negative("push.start", self.start, ParameterError)
        positive("push.duration", self.duration, ParameterError)
        object.__setattr__(
            self, "force", finite_vector("push.force", self.force, 3, ParameterError)
        )


@dataclass(frozen=True)
class WalkResult:
    """Everything recorded during one simulated walk. Arrays have one row per physics step.

    Attributes:
        times: time after each physics step [s], (n,).
        zmp: sensor ZMP (x, y) in the world [m], (n, 2); NaN without contact.
        com: measured whole-body CoM (x, y, z) [m], (n, 3).
        com_target: the controller's CoM target at the same times [m], (n, 3).
        joint_names: the 25 joint names (columns of the joint arrays).
        joint_angles: [rad], (n, 25).
        joint_torques: applied motor torques [N m], (n, 25).
        contact: per foot (columns ``FEET`` = left, right) whether any of its pads is loaded, (n, 2).
        pad_forces: normal force of each pad [N], (n, 8): left FL FR RL RR, right FL FR RL RR.
        sole_positions: sole-frame origins of the left and right foot [m], (n, 2, 3).
        trajectory: the planned CoM at the generator's rate, world frame.
        reference_fine: the plan's ZMP reference sampled at the physics rate (phases, polygons).
        plan: the plan walked (DSPs as used by the reference).
        generator: registered generator name. generator_params: its parameters.
        com_height: the CoM height H the generator used [m].
        generator_dt, physics_dt, ik_dt: periods [s]. swing_height: [m].
        fell: whether the robot fell. time_of_fall: when [s] (None if it did not).
        fall_reason: why the walk ended early (fall or IK), None if it did not.
        completed: the whole plan was walked without fall or IK failure.
        steps_completed: swings whose landing time was reached before the walk ended.
        distance_m: horizontal distance between the feet's midpoint at the start and at the end [m].
        wall_time_s: wall time of the whole call (planning, IK, physics, measurements) [s].
        timings: wall time of each part [s] (``generation``, ``ik``, ``simulation``).
        seed: the seed. settings: the remaining settings, for the record.
        terrain: the terrain walked on (None: the flat plane).
        vertical_zmp_error: per recorded sample, the ZMP shift the planned CoM's vertical motion
            causes (:meth:`WalkingController.vertical_zmp_error`) [m], (n, 2).
    """

    times: np.ndarray
    zmp: np.ndarray
    com: np.ndarray
    com_target: np.ndarray
    joint_names: tuple[str, ...]
    joint_angles: np.ndarray
    joint_torques: np.ndarray
    contact: np.ndarray
    pad_forces: np.ndarray
    sole_positions: np.ndarray
    trajectory: Trajectory
    reference_fine: ZmpReference
    plan: FootstepPlan
    generator: str
    generator_params: Mapping[str, Any]
    com_height: float
    generator_dt: float
    physics_dt: float
    ik_dt: float
    swing_height: float
    fell: bool
    time_of_fall: float | None
    fall_reason: str | None
    completed: bool
    steps_completed: int
    distance_m: float
    wall_time_s: float
    timings: Mapping[str, float] = field(default_factory=dict)
    seed: int = 0
    settings: Mapping[str, Any] = field(default_factory=dict)
    terrain: Any = None
    vertical_zmp_error: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.times.size)

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.times[-1]) if self.times.size else 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second (whole call)."""
        return self.duration / self.wall_time_s if self.wall_time_s > 0 else math.inf


class _Probe:
    """The per-step measurements, with as few PyBullet calls as possible."""

    def __init__(self, world: HoapWorld) -> None:
        c = world.client
        self.c, self.robot, self.plane = c, world.robot, world.plane
        self.grounds = tuple(getattr(world, "ground_bodies", (world.plane,)))
        li = world.link_index
        self.pads = [li[f"{_SIDE[f]}LEG_FSR_{s}"] for f in FEET for s in SENSOR_NAMES]
        self.soles = [li[f"{_SIDE[f]}LEGEE"] for f in FEET]
        self.pad_slot = {j: k for k, j in enumerate(self.pads)}
        feet = {li[n] for n in ("RLEG6", "LLEG6", "RLEGEE", "LLEGEE")}
        self.allowed = feet | set(self.pads)
        self.names = {v: k for k, v in li.items()}
        masses = {j: c.getDynamicsInfo(self.robot, j)[0] for j in range(c.getNumJoints(self.robot))}
        self.massive = [j for j, m in masses.items() if m > 0.0]
        self.base_mass = c.getDynamicsInfo(self.robot, -1)[0]
        self.masses = np.array([masses[j] for j in self.massive])
        self.total = self.base_mass + float(self.masses.sum())
        self.state_links = self.massive + self.pads + self.soles
        nm = len(self.massive)
        self.sl_pads = slice(nm, nm + 8)
        self.sl_soles = slice(nm + 8, nm + 10)
        self.joints = [world.joint_index[n] for n in JOINT_NAMES]

    def read(self):
        c, robot = self.c, self.robot
        forces = np.zeros(8)
        illegal = None
        for ground in self.grounds:
            for pt in c.getContactPoints(bodyA=robot, bodyB=ground):
                slot = self.pad_slot.get(pt[3])
                if slot is not None:
                    forces[slot] += pt[9]
                elif pt[3] not in self.allowed and illegal is None:
                    illegal = self.names.get(pt[3], str(pt[3]))
        states = c.getLinkStates(robot, self.state_links, computeForwardKinematics=True)
        pos = np.array([s[0] for s in states])
        frames = np.array([s[4] for s in states])
        base_pos, base_orn = c.getBasePositionAndOrientation(robot)
        nm = len(self.massive)
        com = (self.masses @ pos[:nm] + self.base_mass * np.asarray(base_pos)) / self.total
        js = c.getJointStates(robot, self.joints)
        return (
            forces,
            frames[self.sl_pads],
            frames[self.sl_soles],
            com,
            base_pos,
            base_orn,
            js,
            illegal,
        )


def simulate_walk(
    plan: FootstepPlan,
    generator_name: str,
    generator_params: Mapping[str, Any] | None = None,
    *,
    generator_dt: float = 0.05,
    physics_dt: float = 0.001,
    swing_height: float = 0.02,
    seed: int = 0,
    com_height: float | None = None,
    reference_shape: str = "linear",
    ik_dt: float = 0.005,
    pelvis_mode: str = "fixed_offset",
    plan_per_step: bool = True,
    position_gain: float | None = None,
    lateral_friction: float = 1.0,
    solver_iterations: int = 100,
    fall: FallCriteria | None = None,
    pushes: Sequence[Push] = (),
    sensor_noise_n: float = 0.0,
    settle_time: float = 0.0,
    max_time: float | None = None,
    terrain: Any = None,
    com_rise_fraction: float | None = None,
    swing_window: tuple[float, float] | None = None,
    controller_options: Mapping[str, Any] | None = None,
    initial_pose: Mapping[str, float] | None = None,
    on_step: Callable[[float, HoapWorld], None] | None = None,
    gui: bool = False,
) -> WalkResult:
    """Walk ``plan`` with the CoM of generator ``generator_name`` on the PyBullet HOAP-2.

    Args:
        plan: footstep plan in the world frame (flat ground: z = 0).
        generator_name, generator_params: a registered generator and its parameters.
        generator_dt: generator sampling period [s] (paper: 0.05).
        physics_dt: PyBullet step [s] (1 kHz default); servo targets are set every step.
        swing_height: swing-foot clearance [m].
        seed: seeds the sensor noise (the only random element).
        com_height: H [m] for the generator; default the robot's walking CoM height
            (:func:`~zmpbench.sim.controller.walking_com_height`).
        reference_shape, ik_dt, pelvis_mode, plan_per_step: see
            :class:`~zmpbench.sim.controller.WalkingController`.
        position_gain: PyBullet servo position gain (bandwidth gain / physics_dt in 1/s);
            default :data:`DEFAULT_SERVO_BANDWIDTH` * physics_dt (500 1/s, a stiff position servo:
            softer servos sag under the load, the swing foot touches down early and the landing
            impact shows in the ZMP and the jerk, see ``docs/simulation.md``). Velocity targets are
            fed forward.
        lateral_friction, solver_iterations: passed to :class:`HoapWorld`.
        fall: fall criteria (default :class:`FallCriteria()`).
        pushes: external forces on the pelvis.
        sensor_noise_n: standard deviation of Gaussian noise on each pad force [N] (0: none).
        settle_time: standing time simulated before the plan starts [s] (not recorded).
        max_time: stop after this simulated time [s] (default: the plan's end).
        terrain: a :class:`zmpbench.terrain.Terrain` (from ``zmpbench.terrain.get_terrain``) built
            in the world instead of the plane; the plan's footsteps should lie on it
            (:func:`zmpbench.terrain.footsteps.terrain_plan`). None: flat ground.
        com_rise_fraction, swing_window: the controller's terrain settings (defaults of
            :class:`WalkingController`).
        controller_options: any other keywords of :class:`WalkingController` (e.g.
            ``heel_off_share``, ``swing_toe_pitch_deg``, ``swing_rise_end`` of the swings up);
            an unknown name is a :class:`ParameterError`.
        initial_pose: the standing pose (default :func:`~zmpbench.sim.controller.crouch_pose`).
        on_step: called as ``on_step(t, world)`` after every physics step (e.g. to render
            snapshots); it must not change the world.
        gui: watch the walk in PyBullet's window (needs a display); the numbers are the same as
            headless.
    """
    t_start = time.perf_counter()
    fall = fall or FallCriteria()
    noise = non_negative("sensor_noise_n", sensor_noise_n, ParameterError)
    rng = np.random.default_rng(seed)
    ctrl = WalkingController(
        plan,
        generator_name,
        generator_params,
        generator_dt=generator_dt,
        physics_dt=physics_dt,
        com_height=com_height,
        swing_height=swing_height,
        reference_shape=reference_shape,
        ik_dt=ik_dt,
        pelvis_mode=pelvis_mode,
        plan_per_step=plan_per_step,
        terrain=terrain,
        initial_pose=initial_pose,
        **({} if com_rise_fraction is None else {"com_rise_fraction": com_rise_fraction}),
        **({} if swing_window is None else {"swing_window": swing_window}),
        **_controller_options(controller_options),
    )
    dt = ctrl.physics_dt
    gain = (
        DEFAULT_SERVO_BANDWIDTH * dt
        if position_gain is None
        else positive("position_gain", position_gain)
    )
    end = ctrl.end_time if max_time is None else min(ctrl.end_time, positive("max_time", max_time))
    n = int(math.floor(end / dt + 1e-9))
    times = (np.arange(n) + 1) * dt
    q_t, qd_t = ctrl.leg_targets(times)
    com_target = ctrl.com_spline(np.clip(times, 0.0, ctrl.reference.times[-1]))
    fine = zmp_reference(ctrl.plan, dt, ctrl.reference.shape)

    zmp = np.full((n, 2), np.nan)
    com = np.zeros((n, 3))
    qa = np.zeros((n, len(JOINT_NAMES)))
    tau = np.zeros((n, len(JOINT_NAMES)))
    contact = np.zeros((n, 2), dtype=bool)
    pad_f = np.zeros((n, 8))
    soles = np.zeros((n, 2, 3))
    fell, t_fall, reason = False, None, None
    t_sim0 = time.perf_counter()
    with HoapWorld(
        timestep=dt,
        position_gain=gain,
        lateral_friction=lateral_friction,
        solver_iterations=solver_iterations,
        terrain=terrain,
        gui=gui,
    ) as world:
        z0_ground = float(np.mean([f.position[2] for f in ctrl.plan.footsteps[:2]]))
        world.reset_pose(
            ctrl.initial_joint_angles(), base_pose=ctrl.initial_base(), ground_height=z0_ground
        )
        if settle_time > 0:
            world.step(int(round(non_negative("settle_time", settle_time) / dt)))
        probe = _Probe(world)
        c, robot = world.client, world.robot
        legs = [world.joint_index[j] for j in ctrl.leg_joint_names]
        max_tau, max_vel, kd = world.max_torque, world.max_velocity, world.velocity_gain
        z0 = c.getBasePositionAndOrientation(robot)[0][2] - z0_ground
        # the pelvis height is measured above the ground under it (terrain) or above z = 0
        z_min = fall.min_height_ratio * z0
        ground_z = 0.0
        cos_tilt = math.cos(math.radians(fall.max_tilt_deg))
        push_list = list(pushes)
        control = c.setJointMotorControl2
        mode = p.POSITION_CONTROL
        k_done = n
        for k in range(n):
            qk, qdk = q_t[k], qd_t[k]
            for i, j in enumerate(legs):
                control(robot, j, mode, targetPosition=qk[i], targetVelocity=qdk[i],
                        positionGain=gain, velocityGain=kd, force=max_tau, maxVelocity=max_vel)  # fmt: skip
            t_k = times[k]
            for push in push_list:
                if push.start <= t_k - dt < push.start + push.duration:
                    at = c.getBasePositionAndOrientation(robot)[0]
                    c.applyExternalForce(robot, -1, push.force, at, p.WORLD_FRAME)
            c.stepSimulation()
            if on_step is not None:
                on_step(float(t_k), world)
            forces, pad_pos, sole_pos, com_k, base_pos, base_orn, js, illegal = probe.read()
            if noise > 0.0:
                forces = np.where(
                    forces > 0.0, np.maximum(forces + rng.normal(0.0, noise, 8), 0.0), 0.0
                )
            loaded = forces > CONTACT_THRESHOLD_N
            if loaded.any():
                zmp[k] = forces[loaded] @ pad_pos[loaded, :2] / forces[loaded].sum()
            com[k] = com_k
            pad_f[k] = forces
            contact[k, 0], contact[k, 1] = loaded[:4].any(), loaded[4:].any()
            soles[k] = sole_pos
            for i, s in enumerate(js):
                qa[k, i] = s[0]
                tau[k, i] = s[3]
            x, y, _, _ = base_orn
            up = 1.0 - 2.0 * (x * x + y * y)
            why = None
            if terrain is not None and k % 10 == 0:
                gz = float(terrain.height(base_pos[0], base_pos[1]))
                ground_z = gz if math.isfinite(gz) else ground_z
            if base_pos[2] - ground_z < z_min:
                why = (
                    f"pelvis height {base_pos[2] - ground_z:.3f} m above the ground < {z_min:.3f} m"
                )
            elif up < cos_tilt:
                why = f"pelvis tilt {math.degrees(math.acos(max(-1.0, up))):.1f} deg > {fall.max_tilt_deg:g} deg"
            elif illegal is not None and fall.foot_contacts_only:
                why = f"link {illegal} touches the ground"
            if why is not None:
                fell, t_fall, reason, k_done = True, float(t_k), why, k + 1
                break
    t_sim = time.perf_counter() - t_sim0
    if not fell and ctrl.ik_error is not None:
        t_fall = ctrl.ik_error.time
        reason = f"ik: {ctrl.ik_error.message}"
    sl = slice(0, k_done)
    arrays = [a[sl] for a in (times, zmp, com, com_target, qa, tau, contact, pad_f, soles)]
    for a in arrays:
        a.setflags(write=False)
    times_r, zmp_r, com_r, com_t_r, qa_r, tau_r, contact_r, pad_r, soles_r = arrays
    t_end = float(times_r[-1]) if times_r.size else 0.0
    b = ctrl.plan.phase_times()
    landings = np.array([b[2 * j + 3] for j in range(ctrl.plan.n_swings)])
    steps = int(np.sum(landings <= t_end + 1e-9))
    distance = 0.0
    if times_r.size:
        mid0 = soles_r[0].mean(axis=0)[:2]
        mid1 = soles_r[-1].mean(axis=0)[:2]
        distance = float(np.linalg.norm(mid1 - mid0))
    completed = (not fell) and ctrl.ik_error is None and k_done == n and (max_time is None)
    return WalkResult(
        times=times_r,
        zmp=zmp_r,
        com=com_r,
        com_target=com_t_r,
        joint_names=JOINT_NAMES,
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
        fell=fell,
        time_of_fall=t_fall,
        fall_reason=reason,
        completed=completed,
        steps_completed=steps,
        distance_m=distance,
        wall_time_s=time.perf_counter() - t_start,
        timings={"generation": ctrl.generation_time, "ik": ctrl.ik_time, "simulation": t_sim},
        seed=int(seed),
        terrain=terrain,
        vertical_zmp_error=_frozen(ctrl.vertical_zmp_error(times_r)),
        settings={
            "reference_shape": ctrl.reference.shape,
            "pelvis_mode": ctrl.pelvis_mode,
            "plan_per_step": ctrl.plan_per_step,
            "position_gain": gain,
            "lateral_friction": lateral_friction,
            "solver_iterations": solver_iterations,
            "fall": fall,
            "pushes": tuple(pushes),
            "sensor_noise_n": noise,
            "settle_time": settle_time,
            "com_rise_fraction": ctrl.com_rise_fraction,
            "swing_window": ctrl.swing_window,
            "heel_off_share": ctrl.heel_off_share,
            "swing_toe_pitch_deg": math.degrees(ctrl.swing_toe_pitch),
            "swing_toe_peak": ctrl.swing_toe_peak,
            "swing_toe_end": ctrl.swing_toe_end,
            "swing_rise_end": ctrl.swing_rise_end,
            "swing_up_com_lift": ctrl.swing_up_com_lift,
            "swing_down_com_lift": ctrl.swing_down_com_lift,
        },
    )


def _controller_options(options: Mapping[str, Any] | None) -> dict[str, Any]:
    """``controller_options`` checked against :class:`WalkingController`'s keywords."""
    import inspect

    opts = dict(options or {})
    # simulate_walk sets these itself (its own arguments; the generator it calls generator_name)
    own = set(inspect.signature(simulate_walk).parameters) | {"self", "generator"}
    known = set(inspect.signature(WalkingController.__init__).parameters) - own
    for name in opts:
        if name not in known:
            raise ParameterError(
                f"controller_options[{name!r}]", opts[name], f"one of {sorted(known)}"
            )
    return opts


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
