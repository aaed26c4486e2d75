"""The control loop: sense -> estimate -> plan (generator tick) -> stabilize -> IK -> act -> step.

:func:`run_loop` drives a :class:`~zmpbench.sim.world.World` with a
:class:`~zmpbench.sim.controller.WalkingController` and records what :class:`WalkResult` keeps.
At every control tick (``timing.control_dt``, default every physics step):

1. **sense**: the last :class:`~zmpbench.sim.world.Measurement`;
2. **estimate**: the estimator's :class:`~zmpbench.sim.estimation.StateEstimate`, only when
   something reads it: for a stabilizer that is not the identity, at the step where the next IK
   knot is solved (its correction is evaluated there); every IK period (and at each generator
   tick) for re-planning;
3. **plan**: open loop reads the plan computed once (:class:`WalkingController`); with
   ``feedback.mode = "replan"``, at each generator tick the generator's session plans the tick
   from the estimated CoM (:class:`OnlineTargets`);
4. **stabilize**: the CoM command passes through the stabilizer (the identity by default);
5. **IK**: open loop with the identity reads the precomputed joint-target spline (so its numbers
   are those of the plan-ahead controller, bit for bit); otherwise the legs are solved online
   at the IK knots and interpolated linearly between them;
6. **act**: the leg servos' targets; pushes; one physics step.

A fall ends the loop (the pelvis too low or tilted, a non-foot link on the ground), as does an IK
target out of reach or a generator that cannot plan the tick (an infeasible QP); each is a result,
recorded with its time and reason (``"ik: ..."``, ``"generator: ..."``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from zmpbench.errors import CapabilityError, ParameterError
from zmpbench.frames import Frame
from zmpbench.registry import CoMState
from zmpbench.robots import UnreachableError
from zmpbench.sim.controller import reference_in_frame
from zmpbench.sim.estimation import CONTACT_THRESHOLD_N
from zmpbench.sim.settings import WalkSettings


class OnlineTargets:
    """The CoM command and the leg angles computed during the walk (re-planning or a
    stabilizer), from the controller's plan, feet and pelvis rotations.

    What the generator re-plans from is the tracking error, not the raw estimate: the commanded
    CoM plus (the estimated CoM minus the robot model's CoM of the commanded pose). The fixed
    CoM-pelvis offset of the paper's pelvis rule (Fig. 6) leaves the model CoM of the commanded pose
    up to ~15 mm from the CoM command; fed the raw estimate, the MPC would try to remove that
    bias within one period and its ZMP constraints become infeasible. The velocity is the
    commanded one (``feedback.replan_velocity = "plan"``, the default) or the estimator's; the
    acceleration the last commanded one (a robot measures none).

    The command between generator samples is the generator model's own motion: from sample ``j``
    with state (c, v, a) and jerk u, ``c + v t + a t^2/2 + u t^3/6`` (the cart-table models of
    preview control and the MPC hold the jerk over a sample). Before the first re-plan it is the
    plan's CoM spline. The height is the plan's height schedule.

    The sessions plan from the reference of the plan the controller was given
    (``WalkingController.generator_reference``), as its first run did: for a generator that
    chooses footsteps, not from the reference of the footsteps it chose. Its re-chosen footsteps
    do not move the feet (planned once, before the walk: ``docs/generators/herdt_mpc.md``).
    """

    def __init__(self, ctrl: Any, replan: bool, times: np.ndarray | None = None) -> None:
        self.ctrl = ctrl
        self._plan_com = _PlanCom(ctrl, times)
        self.velocity_from_plan = ctrl.settings.feedback.replan_velocity == "plan"
        self.replan_enabled = replan
        traj = ctrl.trajectory
        self.dt = ctrl.generator_dt
        self.rows = {
            "com": np.array(traj.com), "vel": np.array(traj.com_velocity),
            "acc": np.array(traj.com_acceleration), "jerk": np.array(traj.com_jerk),
        }  # fmt: skip
        self.replanned_from: int | None = None
        self.n = len(ctrl.reference)
        self._sessions: dict[bytes, tuple[Frame, Any]] = {}
        self._prepared = None
        self._knot_q: dict[int, np.ndarray] = {}
        self.replans = 0
        #: IK knots whose leg targets were held within the leg's limits (``ik_limits = "clamp"``)
        self.ik_clamped = 0
        if replan:
            gen = ctrl.generator
            caps = gen.capabilities
            if not caps.replans_from_state:
                raise CapabilityError(
                    gen.name, "replans_from_state",
                    "feedback.mode='replan' needs a generator that plans from a measured state",
                )  # fmt: skip
            if ctrl.pelvis_mode != "fixed_offset":
                raise ParameterError(
                    "com_height.pelvis_mode", ctrl.pelvis_mode, "'fixed_offset' when re-planning"
                )
            ref = ctrl.generator_reference
            self._prepared = gen.setup(ctrl.model, ref.dt)
            self.period = gen.session(ref, ctrl.model, self._prepared).period_samples

    # -- generator ticks ---------------------------------------------------------------------
    def frame_at(self, t: float) -> Frame:
        for start, end, frame in self.ctrl.segment_frames():
            if start - 1e-9 <= t < end - 1e-9:
                return frame
        return self.ctrl.segment_frames()[-1][2]

    def replan(self, k: int, estimate: Any) -> None:
        """Plan generator tick ``k`` (its first sample) from ``estimate`` (world frame)."""
        ctrl = self.ctrl
        frame = self.frame_at(k * self.dt)
        key = frame.matrix.tobytes()
        if key not in self._sessions:
            ref = reference_in_frame(ctrl.generator_reference, frame)
            self._sessions[key] = (frame, ctrl.generator.session(ref, ctrl.model, self._prepared))
        frame, session = self._sessions[key]
        r2 = frame.rotation[:2, :2]
        t = k * self.dt
        measured = self.commanded(t)[:2] + (np.asarray(estimate.com[:2]) - self.pose_com(t)[:2])
        state = CoMState(
            position=frame.xy_from_world(measured[None, :])[0],
            velocity=r2.T
            @ (
                self.rows["vel"][k]
                if self.velocity_from_plan
                else np.asarray(estimate.com_velocity[:2])
            ),
            acceleration=r2.T @ self.rows["acc"][k],
        )
        out = session.step(k, state)
        m = out.com.shape[0]
        rows = self.rows
        rows["com"][k : k + m] = frame.xy_to_world(out.com)
        rows["vel"][k : k + m] = out.com_velocity @ r2.T
        rows["acc"][k : k + m] = out.com_acceleration @ r2.T
        rows["jerk"][k : k + m] = out.com_jerk @ r2.T
        if self.replanned_from is None:
            self.replanned_from = k
        self.replans += 1
        t0 = k * self.dt
        self._knot_q = {i: q for i, q in self._knot_q.items() if i * ctrl.ik_dt <= t0 + 1e-12}

    def commanded(self, t: float) -> np.ndarray:
        """The CoM command (3,) at ``t`` as the IK last solved it (the latest knot's)."""
        return self.com_at(self.ctrl.ik_dt * math.floor(t / self.ctrl.ik_dt + 1e-9))

    def pose_com(self, t: float) -> np.ndarray:
        """The robot model's CoM (3,) of the pose commanded at the IK knot of ``t``: what the
        estimator would see if the robot followed its joint targets exactly."""
        ctrl = self.ctrl
        i = min(int(math.floor(t / ctrl.ik_dt + 1e-9)), len(ctrl.all_knot_times) - 1)
        q = self.knot_q(i, lambda _t, c: c)
        rot = ctrl.all_knot_rots[i]
        base = np.eye(4)
        base[:3, :3] = rot
        base[:3, 3] = self.com_at(float(ctrl.all_knot_times[i])) - rot @ ctrl.com_offset
        pose = dict(ctrl.initial_pose, **dict(zip(ctrl.leg_joint_names, q.tolist(), strict=True)))
        return np.asarray(ctrl.robot.whole_body_com(pose, base), dtype=float)

    def com_at(self, t: float) -> np.ndarray:
        """The CoM command (3,) [m] at time ``t``."""
        tt = min(max(t, 0.0), self._plan_com.end)
        plan = self._plan_com.at(tt)
        j = min(int(math.floor(tt / self.dt + 1e-9)), self.n - 1)
        if self.replanned_from is None or j < self.replanned_from:
            return plan
        r = self.rows
        tau = tt - j * self.dt
        t2, t3 = tau**2, tau**3
        # c + v tau + a tau^2 / 2 + u tau^3 / 6 per axis, in the order numpy's rows added it
        (c0, c1), (v0, v1) = r["com"][j].tolist(), r["vel"][j].tolist()
        (a0, a1), (u0, u1) = r["acc"][j].tolist(), r["jerk"][j].tolist()
        x = c0 + v0 * tau + a0 * t2 / 2 + u0 * t3 / 6
        y = c1 + v1 * tau + a1 * t2 / 2 + u1 * t3 / 6
        return np.array([x, y, plan[2]])

    # -- online IK ------------------------------------------------------------------------------
    def knot_q(
        self,
        i: int,
        stabilize: Callable[[float, np.ndarray], np.ndarray],
        offsets: Callable[[], np.ndarray | None] | None = None,
    ) -> np.ndarray:
        """Leg angles (12,) at IK knot ``i`` for the (stabilized) CoM command, plus the
        stabilizer's leg ``offsets`` (read after ``stabilize``), within the joints' ranges."""
        q = self._knot_q.get(i)
        if q is None:
            ctrl = self.ctrl
            i = min(i, len(ctrl.all_knot_times) - 1)
            t = float(ctrl.all_knot_times[i])
            com = stabilize(t, self.com_at(t))
            pelvis = com - ctrl.all_knot_rots[i] @ ctrl.com_offset
            q = ctrl.solve_legs_at(i, pelvis)
            clamped = ctrl.last_clamped
            extra = None if offsets is None else offsets()
            if extra is not None:
                q = q + extra
                clamped = self._check_limits(q, pelvis) or clamped
            self.ik_clamped += clamped
            self._knot_q[i] = q
        return q

    def _check_limits(self, q: np.ndarray, pelvis: np.ndarray) -> bool:
        """An ``UnreachableError`` when a leg angle with the stabilizer's offsets leaves its
        range (an IK stop, as the IK's own limits are); with ``feedback.ik_limits = "clamp"``
        the angles are held within their ranges in place instead (returns whether any was)."""
        robot = self.ctrl.robot
        if not hasattr(self, "_limits"):
            names = robot.leg_joint_names("R") + robot.leg_joint_names("L")
            lim = robot.joint_limits()
            self._limits = (names, np.array([lim[n] for n in names]))
        names, lim = self._limits
        bad = np.flatnonzero((q < lim[:, 0]) | (q > lim[:, 1]))
        if bad.size and self.ctrl.ik_clamp:  # held within the ranges (feedback.ik_limits)
            np.clip(q, lim[:, 0], lim[:, 1], out=q)
            return True
        if bad.size:
            j = int(bad[0])
            target = np.eye(4)
            target[:3, 3] = pelvis
            raise UnreachableError(
                "R" if j < 6 else "L", target, names[j],
                f"needs {math.degrees(q[j]):.3f} deg outside "
                f"[{math.degrees(lim[j, 0]):.1f}, {math.degrees(lim[j, 1]):.1f}] deg "
                "with the stabilizer's offset",
            )  # fmt: skip
        return False

    def targets(self, t: float, stabilize, offsets=None) -> tuple[np.ndarray, np.ndarray]:
        """Leg position and velocity targets at time ``t``: linear between IK knots."""
        ik_dt = self.ctrl.ik_dt
        i = int(math.floor(t / ik_dt + 1e-9))
        q0, q1 = self.knot_q(i, stabilize, offsets), self.knot_q(i + 1, stabilize, offsets)
        u = (t - i * ik_dt) / ik_dt
        return q0 + (q1 - q0) * u, (q1 - q0) / ik_dt


class _PlanCom:
    """The plan's CoM spline (``ctrl.com_spline``) at times ``tt`` in [0, end of the
    reference], read at every physics step and IK knot by :meth:`OnlineTargets.com_at`: its
    values at the IK knots and at ``times`` (the loop's physics steps, clipped) are evaluated
    once, in one call (a spline evaluates each point on its own, so these are its values at each
    time bit for bit), and looked up by time; any other time is evaluated as it comes.
    Read-only once made: a deep copy of the loop's state (a snapshot) shares it."""

    def __init__(self, ctrl: Any, times: np.ndarray | None) -> None:
        self.spline = ctrl.com_spline
        self.end = float(ctrl.reference.times[-1])
        parts = [np.asarray(ctrl.all_knot_times, dtype=float)]
        if times is not None:
            parts.append(np.asarray(times, dtype=float))
        at = np.clip(np.concatenate(parts), 0.0, self.end)
        self._values = self.spline(at)
        self._row = {t: i for i, t in enumerate(at.tolist())}

    def __deepcopy__(self, memo: dict) -> _PlanCom:
        return self

    def at(self, tt: float) -> np.ndarray:
        """``spline(tt)`` (3,), a new array."""
        row = self._row.get(tt)
        return self.spline(tt) if row is None else self._values[row].copy()


def sensor_zmp(
    forces: np.ndarray, positions: np.ndarray, zmp: np.ndarray, contact: np.ndarray
) -> None:
    """The sensor ZMP ``sum f_i p_i / sum f_i`` over the pads loaded above
    :data:`~zmpbench.sim.estimation.CONTACT_THRESHOLD_N` (NaN where none is) into ``zmp``
    (n, 2), and each foot's contact (any of its pads loaded; left pads first) into ``contact``
    (n, 2), from the pad forces (n, 8) and contact points (n, 8, 3) of the steps.

    Vectorised over the steps (the loop used to do it per step: ~10 numpy calls each); equal
    to the per-step sums to round-off (a BLAS product and numpy's pairwise sum add in another
    order), and nothing during the walk reads it.
    """
    loaded = forces > CONTACT_THRESHOLD_N
    half = forces.shape[1] // 2
    contact[:, 0], contact[:, 1] = loaded[:, :half].any(axis=1), loaded[:, half:].any(axis=1)
    w = np.where(loaded, forces, 0.0)
    total = w.sum(axis=1)
    some = loaded.any(axis=1)
    zmp[some] = np.einsum("np,npi->ni", w[some], positions[some, :, :2]) / total[some, None]


@dataclass
class LoopRecord:
    """What :func:`run_loop` recorded, one row per physics step (see :class:`WalkResult`)."""

    times: np.ndarray
    zmp: np.ndarray
    com: np.ndarray
    com_target: np.ndarray
    joint_angles: np.ndarray
    joint_torques: np.ndarray
    contact: np.ndarray
    pad_forces: np.ndarray
    pad_positions: np.ndarray
    sole_positions: np.ndarray
    fell: bool
    time_of_fall: float | None
    fall_reason: str | None
    steps_done: int
    replans: int
    estimates: list
    ik_clamped_knots: int = 0


def run_loop(
    ctrl: Any,
    world: Any,
    settings: WalkSettings,
    n: int,
    estimator: Any,
    stabilizer: Any,
    rng: np.random.Generator,
    terrain: Any = None,
    on_step: Callable[[float, Any], None] | None = None,
    ground_height: float = 0.0,
    pushes: tuple | None = None,
) -> LoopRecord:
    """Run ``n`` physics steps of the loop (module docstring); the world is already reset.
    ``pushes``: the :class:`~zmpbench.sim.settings.Push` list to apply (default the settings'
    ``disturbances.pushes``; :func:`~zmpbench.sim.simulate_walk` adds the converted impulses)."""
    from zmpbench.sim.walk_loop import WalkLoop

    loop = WalkLoop(
        ctrl, world, settings, n, estimator, stabilizer, rng, terrain=terrain, on_step=on_step,
        ground_height=ground_height, pushes=pushes,
    )  # fmt: skip
    loop.advance()
    return loop.record()
