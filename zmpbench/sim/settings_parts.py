"""The parts of :class:`~zmpbench.sim.settings.WalkSettings`, one frozen, validated dataclass per
concern (timing, swing, CoM height, servo, feedback, fall; the contact and the disturbances have
their own modules, :mod:`.settings_contact` and :mod:`.settings_disturbances`), and the constants
and checks they share. Import them from :mod:`zmpbench.sim.settings`, which assembles
them into the whole."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from zmpbench.checks import boolean, finite_vector
from zmpbench.checks import in_range as _in_range
from zmpbench.errors import ParameterError
from zmpbench.sim.engine_defaults import ENGINE_DEFAULT, is_engine_default

#: Transfer shapes of :func:`zmpbench.zmp_reference`.
REFERENCE_SHAPES = ("switch", "linear", "cosine", "quintic")
PELVIS_MODES = ("fixed_offset", "com_feedback")
FEEDBACK_MODES = ("open_loop", "replan")
ESTIMATORS = ("kinematic", "ground_truth")
#: What a leg target past the leg's limits does (``feedback.ik_limits``).
IK_LIMITS = ("stop", "clamp")
ENGINES = ("pybullet", "mujoco")
#: Each engine's name as written in prose and figures.
ENGINE_TITLES = {"pybullet": "PyBullet", "mujoco": "MuJoCo"}
#: Sole models (``contact.sole``): four rigid sensor pads, or a Webots-like box sole.
SOLES = ("pads", "box")
#: Servo models (``servo.model``): the stiff position servo, or Webots' motor (velocity-controlled
#: position servo, P = 10 1/s, 5 rad/s, 9 N m).
SERVO_MODELS = ("stiff", "webots")
#: MuJoCo's no-slip iterations by default (``contact.noslip_iterations``).
DEFAULT_NOSLIP_ITERATIONS = 10
#: PyBullet's constraint solvers (``contact.solver``: :mod:`zmpbench.sim.pybullet_solver`); the
#: solver's default and its constraint-force mixing's (``contact.cfm``) are the engine's
#: (:data:`~zmpbench.sim.engine_defaults.ENGINE_DEFAULTS`).
PYBULLET_SOLVERS = ("si", "dantzig")
#: Largest accepted ``contact.cfm``: with Dantzig at 1e-4 the fig9 walk's jerk is already 78 %
#: above the converged value (``docs/simulation.md``).
MAX_PYBULLET_CFM = 1e-2
#: Default servo bandwidth [1/s]: PyBullet position gain = bandwidth * physics_dt.
DEFAULT_SERVO_BANDWIDTH = 500.0
#: Webots' HOAP-2 contact as a spring and damper per contact joint: ODE's soft constraint at step
#: h = 25 ms (the world's basicTimeStep) with softERP 0.5 (the world) and softCFM 0.001 (Webots'
#: default) is k = ERP / (h CFM) and c = (1 - ERP) / CFM (``docs/simulation.md``).
WEBOTS_STEP_S = 0.025
WEBOTS_SOFT_ERP = 0.5
WEBOTS_SOFT_CFM = 0.001
WEBOTS_CONTACT_STIFFNESS = WEBOTS_SOFT_ERP / (WEBOTS_STEP_S * WEBOTS_SOFT_CFM)  # 20,000 N/m
WEBOTS_CONTACT_DAMPING = (1.0 - WEBOTS_SOFT_ERP) / WEBOTS_SOFT_CFM  # 500 N s/m
#: Webots' motor P gain [1/s] (``controlPID 10 0 0``, the Motor default the HOAP-2 proto keeps):
#: commanded velocity = P (target - position), clipped at maxVelocity (``docs/reference/motor.md``).
WEBOTS_MOTOR_P = 10.0
#: Longest simulated walk [s] (``timing.max_time``'s range too; the 1,000-step benchmark walk
#: lasts 1503.7 s) and most physics steps one walk records (each keeps ~100 numbers: 4e6 steps
#: are about 3 GB; 3600 s at the default 1 kHz is 3.6e6).
MAX_SIMULATED_TIME_S = 3600.0
MAX_PHYSICS_STEPS = 4_000_000
#: Most pushes of one walk (the loop checks each at every physics step).
MAX_PUSHES = 1000


def in_range(name: str, value: Any, low: float, high: float, **kw: Any) -> float:
    """:func:`zmpbench.checks.in_range` raising :class:`ParameterError`."""
    kw.setdefault("error", ParameterError)
    return _in_range(name, value, low, high, **kw)


def _choice(name: str, value: Any, choices: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(name, value, f"one of {list(choices)}")
    return value


def _multiple(name: str, value: float, base: float, base_name: str) -> int:
    ratio = value / base
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ParameterError(name, value, f"a whole multiple of {base_name} = {base:g} s")
    return int(round(ratio))


@dataclass(frozen=True)
class TimingSettings:
    """Periods and times [s].

    Attributes:
        generator_dt: the generator's sampling period (paper: 0.05), in [physics_dt, 1].
        physics_dt: the physics step, in [1e-5, 0.01]; by default the engine's
            (:data:`~zmpbench.sim.engine_defaults.ENGINE_DEFAULTS`: PyBullet 2.5 ms, MuJoCo 1 ms).
        control_dt: the control loop's period (sense, plan, stabilize, act), a whole multiple of
            ``physics_dt``; servo targets are held between ticks. Default: every physics step.
        ik_dt: the IK period, a whole multiple of ``physics_dt``; joint targets are splined
            between IK knots (open loop) or interpolated between them (re-planning).
        settle_time: standing time simulated before the plan starts (not recorded), in [0, 60].
        max_time: stop after this simulated time (None: the plan's end), in (0, 3600].
    """

    generator_dt: float = 0.05
    physics_dt: float = ENGINE_DEFAULT  # type: ignore[assignment]
    control_dt: float | None = None
    ik_dt: float = 0.005
    settle_time: float = 0.0
    max_time: float | None = None

    def __post_init__(self) -> None:
        if is_engine_default(self.physics_dt):
            return  # checked once WalkSettings has filled in the engine's step
        pdt = in_range("timing.physics_dt", self.physics_dt, 1e-5, 0.01)
        gdt = in_range("timing.generator_dt", self.generator_dt, 0.0, 1.0, low_open=True)
        if gdt < pdt:
            raise ParameterError("timing.generator_dt", gdt, f">= physics_dt = {pdt:g} s")
        ik = in_range("timing.ik_dt", self.ik_dt, 0.0, 1.0, low_open=True)
        _multiple("timing.ik_dt", ik, pdt, "timing.physics_dt")
        cdt = pdt if self.control_dt is None else in_range(
            "timing.control_dt", self.control_dt, 0.0, 1.0, low_open=True
        )  # fmt: skip
        _multiple("timing.control_dt", cdt, pdt, "timing.physics_dt")
        settle = in_range("timing.settle_time", self.settle_time, 0.0, 60.0)
        for name, v in (("physics_dt", pdt), ("generator_dt", gdt), ("ik_dt", ik),
                        ("settle_time", settle)):  # fmt: skip
            object.__setattr__(self, name, v)
        object.__setattr__(self, "control_dt", None if self.control_dt is None else cdt)
        if self.max_time is not None:
            object.__setattr__(
                self, "max_time", in_range("timing.max_time", self.max_time, 0.0,
                                           MAX_SIMULATED_TIME_S, low_open=True)
            )  # fmt: skip
            if self.max_time / pdt > MAX_PHYSICS_STEPS:
                raise ParameterError(
                    "timing.max_time", self.max_time,
                    f"at most {MAX_PHYSICS_STEPS:,} physics steps (MAX_PHYSICS_STEPS), i.e. "
                    f"<= {MAX_PHYSICS_STEPS * pdt:g} s at physics_dt = {pdt:g} s",
                )  # fmt: skip

    @property
    def control_every(self) -> int:
        """Physics steps per control tick."""
        cdt = self.physics_dt if self.control_dt is None else self.control_dt
        return _multiple("timing.control_dt", cdt, self.physics_dt, "timing.physics_dt")

    @property
    def ik_every(self) -> int:
        """Physics steps per IK knot."""
        return _multiple("timing.ik_dt", self.ik_dt, self.physics_dt, "timing.physics_dt")


@dataclass(frozen=True)
class SwingSettings:
    """The swing foot (see :mod:`zmpbench.sim.controller` for what each number does and why).

    Attributes:
        height: clearance bump [m], in [0, 0.1].
        window: shares of the swing without horizontal motion after lift-off over an edge up and
            before landing over an edge down, both >= 0, summing to < 1.
        toe_pitch_deg: a swing up's sole pitch, toe-down from the horizontal, at its peak [deg],
            in [0, 45].
        toe_peak, toe_end: swing phases where that pitch peaks and where it is gone,
            ``0 < peak < end <= 1``.
        heel_off_share: how long before lift-off the heel of a swing up starts rising, as a share
            of the swing's duration, in [0, 1] (it must fit in the double support).
        rise_end: swing phase by which a swing up has done its vertical travel, in (0, 1].
    """

    height: float = 0.02
    window: tuple[float, float] = (0.1, 0.2)
    toe_pitch_deg: float = 28.0
    toe_peak: float = 0.28
    toe_end: float = 0.7
    heel_off_share: float = 0.1
    rise_end: float = 0.45

    def __post_init__(self) -> None:
        object.__setattr__(self, "height", in_range("swing.height", self.height, 0.0, 0.1))
        w0, w1 = finite_vector("swing.window", self.window, 2, ParameterError)
        if not (w0 >= 0.0 and w1 >= 0.0 and w0 + w1 < 1.0):
            raise ParameterError("swing.window", self.window, "two shares >= 0 summing to < 1")
        object.__setattr__(self, "window", (w0, w1))
        object.__setattr__(
            self, "toe_pitch_deg", in_range("swing.toe_pitch_deg", self.toe_pitch_deg, 0.0, 45.0)
        )
        peak = in_range("swing.toe_peak", self.toe_peak, 0.0, 1.0, low_open=True, high_open=True)
        object.__setattr__(self, "toe_peak", peak)
        object.__setattr__(
            self, "toe_end", in_range("swing.toe_end", self.toe_end, peak, 1.0, low_open=True)
        )
        object.__setattr__(
            self, "heel_off_share", in_range("swing.heel_off_share", self.heel_off_share, 0.0, 1.0)
        )
        object.__setattr__(
            self, "rise_end", in_range("swing.rise_end", self.rise_end, 0.0, 1.0, low_open=True)
        )


@dataclass(frozen=True)
class ComHeightSettings:
    """The CoM height and how it passes over uneven terrain (:func:`com_height_schedule`).

    Attributes:
        height: the CoM height H the generator uses [m], in (0, 2]; None: the robot's walking
            CoM height (:meth:`~zmpbench.robots.Robot.walking_com_height`).
        rise_fraction: share of the feet's height difference the CoM target has risen in double
            support, in [0, 1].
        blend_share: share of the single support over which the CoM passes to the next level,
            in (0, 1].
        swing_up_lift, swing_down_lift: extra CoM height over the single support of a swing up /
            down [m], in [0, 0.05].
        pelvis_mode: ``"fixed_offset"`` (the paper's Fig. 6) or ``"com_feedback"``.
    """

    height: float | None = None
    rise_fraction: float = 0.35
    blend_share: float = 1.0
    swing_up_lift: float = 0.015
    swing_down_lift: float = 0.005
    pelvis_mode: str = "fixed_offset"

    def __post_init__(self) -> None:
        if self.height is not None:
            object.__setattr__(
                self, "height", in_range("com_height.height", self.height, 0.0, 2.0, low_open=True)
            )
        object.__setattr__(
            self, "rise_fraction",
            in_range("com_height.rise_fraction", self.rise_fraction, 0.0, 1.0),
        )  # fmt: skip
        object.__setattr__(
            self, "blend_share",
            in_range("com_height.blend_share", self.blend_share, 0.0, 1.0, low_open=True),
        )  # fmt: skip
        for name in ("swing_up_lift", "swing_down_lift"):
            v = in_range(f"com_height.{name}", getattr(self, name), 0.0, 0.05)
            object.__setattr__(self, name, v)
        _choice("com_height.pelvis_mode", self.pelvis_mode, PELVIS_MODES)


@dataclass(frozen=True)
class ServoSettings:
    """The joints' position servos (velocity targets fed forward).

    Attributes:
        model: ``"stiff"`` (today's position servo at ``bandwidth``) or ``"webots"`` (Webots'
            motor model: commanded velocity = P (q_target - q) with P = 10 1/s, clipped at
            5 rad/s, torque at most 9 N m; ``bandwidth`` and ``position_gain`` are then unused).
        bandwidth: position-servo bandwidth [1/s] (PyBullet's position gain is
            ``bandwidth * physics_dt``), in (0, 1e4]. 500 1/s is a stiff servo: softer servos
            sag under the load and the swing foot touches down early (``docs/simulation.md``).
        velocity_gain: PyBullet's velocity gain, in [0, 10].
        position_gain: PyBullet's position gain itself, in (0, 10], overriding the bandwidth
            (None: ``bandwidth * physics_dt``).
        lock_upper_body: load the joints that are not the legs' (arms, head, waist: a walk holds
            them at their initial angles) as fixed joints at those angles, on either engine:
            fewer servos for the solver (and on MuJoCo fewer degrees of freedom), the same masses
            and the same pose (:mod:`zmpbench.sim.joint_lock`). By default the engine's
            (PyBullet True, MuJoCo False).
    """

    model: str = "stiff"
    bandwidth: float = DEFAULT_SERVO_BANDWIDTH
    velocity_gain: float = 1.0
    position_gain: float | None = None
    lock_upper_body: bool = ENGINE_DEFAULT  # type: ignore[assignment]

    def __post_init__(self) -> None:
        _choice("servo.model", self.model, SERVO_MODELS)
        if not is_engine_default(self.lock_upper_body):
            boolean("servo.lock_upper_body", self.lock_upper_body, ParameterError)
        if self.position_gain is not None:
            object.__setattr__(
                self, "position_gain",
                in_range("servo.position_gain", self.position_gain, 0.0, 10.0, low_open=True),
            )  # fmt: skip
        object.__setattr__(
            self, "bandwidth",
            in_range("servo.bandwidth", self.bandwidth, 0.0, 1e4, low_open=True),
        )  # fmt: skip
        object.__setattr__(
            self, "velocity_gain", in_range("servo.velocity_gain", self.velocity_gain, 0.0, 10.0)
        )


@dataclass(frozen=True)
class FeedbackSettings:
    """What the measured state changes (``docs/simulation.md``, the control loop).

    Attributes:
        mode: ``"open_loop"`` (the paper: plan once, then read the plan; the measured state
            changes nothing) or ``"replan"`` (a generator with ``replans_from_state`` plans each
            tick from the estimated CoM state).
        estimator: ``"kinematic"`` (what a robot has: joint encoders with the kinematics from the
            stance foot, the force sensors, an IMU-like pelvis orientation and rate) or
            ``"ground_truth"`` (the simulator's CoM; a labelled option, never the default).
        stabilizer: a registered stabilizer (:mod:`zmpbench.sim.stabilizer`); ``"identity"``
            changes nothing.
        velocity_filter: time constant [s] of the first-order filter on the estimated CoM
            velocity, in [0, 1] (0: the raw backward difference).
        replan_velocity: the CoM velocity a re-plan starts from: ``"plan"`` (the commanded one;
            only the position error is fed back) or ``"estimate"`` (the estimator's). Default
            ``"plan"``: on the paper walk the kinematic velocity estimate jumps at the first
            stance switch (119 against 58 mm/s planned, at 1.1 s) and the MPC re-planning from it
            oscillates into an infeasible QP at 1.7 s; from the position error alone it walks.
        ik_limits: what a leg target past the leg's limits does: ``"stop"`` (the walk ends as
            an IK stop, counted apart from a fall: the default, and the paper's) or ``"clamp"``
            (each angle held within its range and a target past the reach moved to the stretched
            leg, :meth:`~zmpbench.robots.Robot.leg_ik_clamped`, as a position-controlled robot's
            joint-limit guard does; the walk goes on and ``WalkResult.ik_clamped_knots`` counts
            the knots clamped).
    """

    mode: str = "open_loop"
    estimator: str = "kinematic"
    stabilizer: str = "identity"
    velocity_filter: float = 0.02
    replan_velocity: str = "plan"
    ik_limits: str = "stop"

    def __post_init__(self) -> None:
        _choice("feedback.mode", self.mode, FEEDBACK_MODES)
        _choice("feedback.ik_limits", self.ik_limits, IK_LIMITS)
        _choice("feedback.replan_velocity", self.replan_velocity, ("plan", "estimate"))
        _choice("feedback.estimator", self.estimator, ESTIMATORS)
        if not isinstance(self.stabilizer, str) or not self.stabilizer:
            raise ParameterError("feedback.stabilizer", self.stabilizer, "a stabilizer name")
        object.__setattr__(
            self, "velocity_filter",
            in_range("feedback.velocity_filter", self.velocity_filter, 0.0, 1.0),
        )  # fmt: skip


@dataclass(frozen=True)
class FallCriteria:
    """When the walk counts as a fall.

    Attributes:
        min_height_ratio: fall if the pelvis drops below this fraction of its initial height
            above the ground, in (0, 1).
        max_tilt_deg: fall if the pelvis z axis tilts more than this from the vertical [deg],
            in (0, 90].
        foot_contacts_only: fall if any link other than the feet touches the ground.
    """

    min_height_ratio: float = 0.6
    max_tilt_deg: float = 30.0
    foot_contacts_only: bool = True

    def __post_init__(self) -> None:
        in_range("fall.min_height_ratio", self.min_height_ratio, 0.0, 1.0, low_open=True,
                 high_open=True, error=ParameterError)  # fmt: skip
        in_range("fall.max_tilt_deg", self.max_tilt_deg, 0.0, 90.0, low_open=True,
                 error=ParameterError)  # fmt: skip
        if not isinstance(self.foot_contacts_only, bool):
            raise ParameterError(
                "fall.foot_contacts_only", self.foot_contacts_only, "True or False"
            )
