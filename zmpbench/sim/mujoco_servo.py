"""The servos of :class:`~zmpbench.sim.mujoco_world.MuJoCoWorld` (the mixin
:class:`MuJoCoServo`): the joint targets, and the physics step that drives each servo as
PyBullet's velocity-level position servo (``docs/simulation.md``, the servo section).

Each servo is an equality constraint on its joint angle with ``solref`` from
:func:`~zmpbench.sim.mujoco_model.servo_solref`: MuJoCo then makes the next joint velocity
lambda times the angle error. Before each step the constraint's target is the joint target
(led by the servo's lag times the target velocity for the stiff servo), brought no farther from
the angle than the velocity limit and the torque limit allow in one step. A servo whose
constraint torque exceeds the torque limit is replaced by its motor at the limit until its joint
reaches the commanded velocity.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from zmpbench.errors import ParameterError


class MuJoCoServo:
    """The servo half of :class:`~zmpbench.sim.mujoco_world.MuJoCoWorld`; mixed into it, whose
    constructor sets the model, the data, the target and limit arrays used here."""

    def set_leg_targets(self, q: np.ndarray, qd: np.ndarray) -> None:
        self._q_target[self._legs] = q
        self._qd_target[self._legs] = qd

    def set_joint_targets(self, targets: Mapping[str, float]) -> None:
        col, locked = self._col, self.locked
        for name, q in targets.items():
            if name in locked and float(q) != locked[name]:
                raise ParameterError(f"targets[{name!r}]", q, f"{locked[name]!r}, the locked angle")
        moving = {n: v for n, v in targets.items() if n not in locked}
        idx = [col[name] for name in moving]  # KeyError on an unknown name
        self._q_target[idx] = [float(v) for v in moving.values()]
        self._qd_target[idx] = 0.0

    def step(self, n: int = 1) -> None:
        """``n`` physics steps. Before each, every servo's constraint target is set (the target
        led by the servo's lag times the target velocity for the stiff servo, and no farther from
        the angle than the velocity limit allows); after each, a servo whose constraint torque
        exceeded the torque limit is replaced by its motor at the limit until its joint reaches
        the commanded velocity."""
        m, d = self.model, self.data
        q, target, err, eq_col = self._qpos, self._target, self._err, self._eq_col
        tau_max, nj, step, vmax = self.max_torque, self._nj, self._mj_step, self.max_velocity
        np.multiply(self._qd_target, self._lead, out=target)
        target += self._q_target
        lo, hi, dv, qd, inv_lam = self._lo, self._hi, self._dv_max, self._qvel, 1.0 / self._lam
        maximum, minimum, multiply, subtract, add = (
            np.maximum,
            np.minimum,
            np.multiply,
            np.subtract,
            np.add,
        )
        for _ in range(n):
            # the next velocity lam * err: within the velocity limit, and within what the torque
            # limit can change in one step (the velocity-level servo's acceleration limit)
            subtract(qd, dv, out=lo)
            maximum(lo, -vmax, out=lo)
            multiply(lo, inv_lam, out=lo)
            add(qd, dv, out=hi)
            minimum(hi, vmax, out=hi)
            multiply(hi, inv_lam, out=hi)
            subtract(target, q, out=err)
            maximum(err, lo, out=err)  # np.clip(err, lo, hi), without its Python wrapper
            minimum(err, hi, out=err)
            add(q, err, out=eq_col)
            if self._saturated:
                self._release()
            if self._push is not None:
                d.xfrc_applied[self.root, :3] = self._push
            step(m, d)
            if self._push is not None:
                d.xfrc_applied[self.root, :3] = 0.0
                self._push = None
            if self._saturated:
                self._servo_torques()
            else:  # every servo engaged: their rows come first, in joint order
                self._tau[:] = d.efc_force[:nj]
            torques = self._tau.tolist()  # two builtins on floats: less than two reductions
            if max(torques) > tau_max or min(torques) < -tau_max:
                over = np.abs(self._tau) > tau_max
                self._sat[over] = np.sign(self._tau[over])
                d.eq_active[over] = 0
                d.ctrl[over] = self._sat[over] * tau_max
                self._saturated = True
        self._kinematics(m, d)
        self._com_pos(m, d)
        self.steps += n
        if self._viewer is not None:
            self._viewer.sync()

    def _servo_torques(self) -> None:
        """Joint torques with some servos saturated: their motors', the others' constraints'."""
        d = self.data
        tau = self._tau
        tau[:] = d.actuator_force
        rows = np.flatnonzero(d.efc_type[: d.nefc] == self._eq_type)
        tau[d.efc_id[rows]] = d.efc_force[rows]

    def _release(self) -> None:
        """Re-engage the servos of saturated joints that reached the commanded velocity."""
        d, sat, lam, vmax = self.data, self._sat, self._lam, self.max_velocity
        q, qt = self._qpos, self._q_target
        v_cmd = (self._qd_target if self._lead else 0.0) + lam * (qt - q)
        np.clip(v_cmd, -vmax, vmax, out=v_cmd)
        done = (sat != 0.0) & (sat * (v_cmd - self._qvel) <= 0.0)
        if done.any():
            sat[done] = 0.0
            d.eq_active[done] = 1
            d.ctrl[done] = 0.0
        self._saturated = bool(sat.any())
