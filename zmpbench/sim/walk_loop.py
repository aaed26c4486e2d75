"""The control loop as an object that can stop, be saved and resume (:class:`WalkLoop`).

:func:`zmpbench.sim.loop.run_loop` is ``WalkLoop(...).advance()`` then ``.record()``: the same
steps in the same order (:mod:`zmpbench.sim.loop` describes them). Holding the loop's state in an
object lets a caller stop it at a physics step (:meth:`WalkLoop.advance` with ``until``), take a
:class:`LoopSnapshot` (:meth:`WalkLoop.snapshot`: the engine's state by
:meth:`~zmpbench.sim.world.World.save_state` and a deep copy of everything the loop changes: the
records so far, the re-planning sessions, the estimator's filter, the stabilizer's state, the
servo delay line, the noise generator, the last measurement and estimate), and go back to it as
often as it likes (:meth:`WalkLoop.restore`), changing the pushes in between
(:attr:`WalkLoop.pushes`). The robustness study (``analysis.robustness``) starts every bisection
walk from a state saved just before the push this way. A resumed walk gives the numbers of the
uninterrupted one bit for bit (``tests/sim/test_snapshot.py``, both engines).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from zmpbench.errors import ParameterError, SolverError
from zmpbench.robots import UnreachableError
from zmpbench.sim.disturbances import TargetDelay, active_push_force, sensed_forces

#: What :meth:`WalkLoop.snapshot` deep-copies (everything the loop changes but the engine).
_STATE = (
    "k", "zmp", "com", "com_target", "qa", "tau", "contact", "pad_f", "pad_p", "soles",
    "ground_z", "fell", "t_fall", "reason", "k_done", "meas", "estimate", "estimates",
    "targets", "estimator", "stabilizer", "delay", "rng",
)  # fmt: skip


@dataclass(frozen=True)
class LoopSnapshot:
    """A saved loop (:meth:`WalkLoop.snapshot`): restore it with :meth:`WalkLoop.restore` on the
    loop (and world) that made it, any number of times.

    Attributes:
        k: the physics steps done when it was taken. t: their time [s].
        world_token: the engine's saved state. state: the loop's own (a private deep copy).
    """

    k: int
    t: float
    world_token: Any
    state: dict
    owner: int


class WalkLoop:
    """The loop of :func:`~zmpbench.sim.loop.run_loop` over ``n`` physics steps (arguments as
    there); the world is already reset. Call :meth:`advance`, then :meth:`record`."""

    def __init__(
        self, ctrl: Any, world: Any, settings: Any, n: int, estimator: Any, stabilizer: Any,
        rng: np.random.Generator, terrain: Any = None,
        on_step: Callable[[float, Any], None] | None = None, ground_height: float = 0.0,
        pushes: tuple | None = None,
    ) -> None:  # fmt: skip
        from zmpbench.sim.loop import OnlineTargets

        self.ctrl, self.world, self.settings, self.n = ctrl, world, settings, n
        self.estimator, self.stabilizer, self.rng = estimator, stabilizer, rng
        self.terrain, self.on_step = terrain, on_step
        self.dt = dt = settings.timing.physics_dt
        self.times = (np.arange(n) + 1) * dt
        self.replan = replan = settings.feedback.mode == "replan"
        self.online = online = replan or not stabilizer.is_identity
        self.targets = OnlineTargets(ctrl, replan, self.times) if online else None
        if online:
            stabilizer.attach(ctrl.robot, self.targets.pose_com)
        self.observes = online and stabilizer.observes_pads
        self.q_t = self.qd_t = None
        if not online:
            self.q_t, self.qd_t = ctrl.leg_targets(self.times)
        self.com_target = ctrl.com_spline(np.clip(self.times, 0.0, ctrl.reference.times[-1]))
        n_joints = len(world.joint_names)
        self.zmp = np.full((n, 2), np.nan)
        self.com = np.zeros((n, 3))
        self.qa = np.zeros((n, n_joints))
        self.tau = np.zeros((n, n_joints))
        self.contact = np.zeros((n, 2), dtype=bool)
        self.n_pads = n_pads = 2 * len(ctrl.robot.sole.pad_names)
        self.pad_f = np.zeros((n, n_pads))
        self.pad_p = np.zeros((n, n_pads, 3))
        self.soles = np.zeros((n, 2, 3))
        dist = settings.disturbances
        self.noise = dist.sensor_noise_n
        self.pushes = dist.pushes if pushes is None else tuple(pushes)
        self.delay = TargetDelay(dist.servo_latency_ticks)
        self.bias = dist.pad_bias(n_pads)
        self.every = settings.timing.control_every
        self.gen_every = int(round(ctrl.generator_dt / dt))
        self.period = self.targets.period if replan else 1
        base0 = world.read()
        fall = settings.fall
        self.z_min = fall.min_height_ratio * (float(base0.base_position[2]) - ground_height)
        self.ground_z = 0.0
        self.cos_tilt = math.cos(math.radians(fall.max_tilt_deg))
        self.fell, self.t_fall, self.reason, self.k_done = False, None, None, n
        self.meas = base0
        self.estimate = None
        self.estimates: list = []
        self.stab_estimate = online and stabilizer.needs_estimate
        self.needs_estimate = replan or self.stab_estimate
        # re-planning reads the estimate at the IK period and each generator tick; a stabilizer
        # at the step whose IK knot it corrects (the next knot is solved when t enters a knot
        # interval); the estimator's model CoM costs ~1 ms, and the velocity filter needs no more
        self.ik_every = settings.timing.ik_every
        self.k = 0

    @property
    def ended(self) -> bool:
        """All ``n`` steps done, or the walk ended early (fall, IK, generator)."""
        return self.k >= self.n or self.reason is not None

    def _stabilize(self, t: float, c: np.ndarray) -> np.ndarray:
        return self.stabilizer.correct(t, c, self.estimate)

    def advance(self, until: int | None = None) -> None:
        """Run physics steps ``k`` from :attr:`k` up to (not including) ``until`` (default
        ``n``), or until the walk ends."""
        stop = self.n if until is None else min(int(until), self.n)
        if stop < self.k:
            raise ParameterError("until", until, f"a step at or after the current one, {self.k}")
        if not self.online and self.on_step is None:
            if self.reason is None:
                self._advance_open(stop)
            return
        ctrl, world, targets, times = self.ctrl, self.world, self.targets, self.times
        dt, every, gen_every, ik_every = self.dt, self.every, self.gen_every, self.ik_every
        replan, online = self.replan, self.online
        needs_estimate, stab_estimate = self.needs_estimate, self.stab_estimate
        estimator, delay, rng, pushes = self.estimator, self.delay, self.rng, self.pushes
        com_target, on_step = self.com_target, self.on_step
        stabilizer, observes = self.stabilizer, self.observes
        meas = self.meas
        k = self.k
        while k < stop and self.reason is None:
            t_start = k * dt
            if k % every == 0:
                if needs_estimate and (
                    (replan and (k % ik_every == 0 or k % gen_every == 0))
                    or (stab_estimate and (k + 1) % ik_every == 0)
                ):
                    self.estimate = estimator.update(t_start, meas, world)
                if online:
                    if replan and k % gen_every == 0:
                        j = int(round(t_start / ctrl.generator_dt))
                        if j % self.period == 0 and j < targets.n:
                            try:
                                targets.replan(j, self.estimate)
                            except (SolverError, UnreachableError) as exc:
                                self.t_fall, self.reason = float(t_start), f"generator: {exc}"
                                self.k_done = k
                                break
                            if len(self.estimates) < 100000:
                                self.estimates.append(self.estimate)
                    try:
                        qk, qdk = targets.targets(
                            float(times[k]), self._stabilize, stabilizer.leg_offsets
                        )
                    except UnreachableError as exc:
                        self.t_fall, self.reason, self.k_done = float(t_start), f"ik: {exc}", k
                        break
                    com_target[k] = targets.com_at(float(times[k]))
                else:
                    qk, qdk = self.q_t[k], self.qd_t[k]
                world.set_leg_targets(*delay(qk, qdk))
            elif online:
                com_target[k] = targets.com_at(float(times[k]))
            t_k = times[k]
            force = active_push_force(pushes, t_k - dt) if pushes else None
            if force is not None:
                world.apply_push(tuple(force))
            world.step()
            if on_step is not None:
                on_step(float(t_k), world)
            meas = world.read()
            forces = sensed_forces(meas.pad_forces, self.noise, self.bias, rng)
            meas.pad_forces = forces  # what the estimator reads too
            if observes:
                stabilizer.observe(float(t_k), forces, meas.pad_positions)
            self.com[k] = meas.com
            self.pad_f[k] = forces  # the ZMP and the contacts from these, in record()
            self.pad_p[k] = meas.pad_positions
            self.soles[k] = meas.sole_positions
            self.qa[k] = meas.joint_angles
            self.tau[k] = meas.joint_torques
            why = self._fall(k, meas.base_position, meas.base_orientation, meas.illegal_contact)
            k += 1
            if why is not None:
                self.fell, self.t_fall, self.reason, self.k_done = True, float(t_k), why, k
                break
        self.k = k if self.reason is None else self.k_done
        self.meas = meas

    def _advance_open(self, stop: int) -> None:
        """:meth:`advance` of an open-loop walk without ``on_step``: the same steps, with the
        world writing each measurement straight into the records
        (:meth:`~zmpbench.sim.world.World.step_record`), bit for bit (tested)."""
        world, times, dt, every = self.world, self.times, self.dt, self.every
        q_t, qd_t, delay, pushes = self.q_t, self.qd_t, self.delay, self.pushes
        noise, bias, rng, pad_f = self.noise, self.bias, self.rng, self.pad_f
        sensed = noise > 0.0 or bias is not None
        k0 = k = self.k
        while k < stop:
            if k % every == 0:
                world.set_leg_targets(*delay(q_t[k], qd_t[k]))
            if pushes:
                force = active_push_force(pushes, times[k] - dt)
                if force is not None:
                    world.apply_push(tuple(force))
            base_pos, orientation, illegal = world.step_record(self, k)
            if sensed:
                pad_f[k] = sensed_forces(pad_f[k], noise, bias, rng)
            why = self._fall(k, base_pos, orientation, illegal)
            k += 1
            if why is not None:
                self.fell, self.t_fall, self.reason, self.k_done = True, float(times[k - 1]), why, k
                break
        self.k = k if self.reason is None else self.k_done
        if k > k0:
            self.meas = world.read()

    def _fall(self, k: int, base_pos: Any, orientation: tuple, illegal: str | None) -> str | None:
        """Why the walk ends at step ``k`` (the pelvis too low or too tilted, a link other than
        a foot on the ground), None if it goes on; the ground under the pelvis is looked up on
        every tenth step."""
        fall, terrain = self.settings.fall, self.terrain
        x, y = orientation[0], orientation[1]
        up = 1.0 - 2.0 * (x * x + y * y)
        if terrain is not None and k % 10 == 0:
            gz = float(terrain.height(base_pos[0], base_pos[1]))
            self.ground_z = gz if math.isfinite(gz) else self.ground_z
        height = base_pos[2] - self.ground_z
        if height < self.z_min:
            return f"pelvis height {height:.3f} m above the ground < {self.z_min:.3f} m"
        if up < self.cos_tilt:
            return (f"pelvis tilt {math.degrees(math.acos(max(-1.0, up))):.1f} deg "
                    f"> {fall.max_tilt_deg:g} deg")  # fmt: skip
        if illegal is not None and fall.foot_contacts_only:
            return f"link {illegal} touches the ground"
        return None

    # -- snapshots ----------------------------------------------------------------------------
    def _shared(self) -> dict[int, Any]:
        """deepcopy memo: what the loop reads but never changes is shared, not copied."""
        ctrl = self.ctrl
        keep = (ctrl, self.world, ctrl.robot, ctrl.generator, ctrl.model, ctrl.reference,
                ctrl.plan, self.settings, self.terrain, self.on_step)  # fmt: skip
        return {id(o): o for o in keep if o is not None}

    def snapshot(self) -> LoopSnapshot:
        """The loop and the engine as they are now (module docstring)."""
        state = {name: getattr(self, name) for name in _STATE}
        state = copy.deepcopy(state, self._shared())
        token = self.world.save_state()
        return LoopSnapshot(self.k, self.k * self.dt, token, state, id(self))

    def restore(self, snap: LoopSnapshot) -> None:
        """Go back to ``snap`` (taken on this loop); it stays usable. :attr:`pushes` is kept."""
        if not isinstance(snap, LoopSnapshot) or snap.owner != id(self):
            raise ParameterError("snapshot", snap, "a LoopSnapshot taken on this loop")
        self.world.restore_state(snap.world_token)
        for name, value in copy.deepcopy(snap.state, self._shared()).items():
            setattr(self, name, value)

    def record(self) -> Any:
        """The :class:`~zmpbench.sim.loop.LoopRecord` of the steps run so far."""
        from zmpbench.sim.loop import LoopRecord, sensor_zmp

        k_done = self.k_done if self.reason is not None else self.k
        self.zmp[:] = np.nan
        self.contact[:] = False
        sensor_zmp(
            self.pad_f[:k_done], self.pad_p[:k_done], self.zmp[:k_done], self.contact[:k_done]
        )
        return LoopRecord(
            times=self.times, zmp=self.zmp, com=self.com, com_target=self.com_target,
            joint_angles=self.qa, joint_torques=self.tau, contact=self.contact,
            pad_forces=self.pad_f, pad_positions=self.pad_p, sole_positions=self.soles,
            fell=self.fell, time_of_fall=self.t_fall, fall_reason=self.reason, steps_done=k_done,
            replans=self.targets.replans if self.targets is not None else 0,
            ik_clamped_knots=self.ctrl.ik_clamped_knots
            + (self.targets.ik_clamped if self.targets is not None else 0),
            estimates=self.estimates,
        )  # fmt: skip
