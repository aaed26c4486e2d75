"""The measurements of :class:`~zmpbench.sim.pybullet_world.PyBulletWorld` (the mixin
:class:`PyBulletSensing`): the pads' normal forces, or the box soles' contact forces split onto
the four sensor positions (:func:`~zmpbench.sim.pybullet_sole.sensor_readings`), from the contact
points of the last step; the pad and sole frames, the whole-body CoM from the link states, the
joints, and the IMU (pelvis orientation and rate)."""

from __future__ import annotations

from itertools import chain

import numpy as np
import pybullet as p

from zmpbench.sim.pybullet_pose import pose_matrix
from zmpbench.sim.pybullet_sole import sensor_readings
from zmpbench.sim.world import Measurement


class PyBulletSensing:
    """What a :class:`~zmpbench.sim.pybullet_world.PyBulletWorld` reads; mixed into it, whose
    constructor sets the client, the body, the link and joint indices and the bound calls read
    here."""

    def read(self) -> Measurement:
        body = self.body
        forces = np.zeros(len(self.pads))
        illegal = None
        box = self.sole == "box"
        on_sole: list[list] = [[], []]
        slots = self._sole_slot if box else self._pad_slot
        for ground in self.ground_bodies:
            for pt in self._contacts(bodyA=body, bodyB=ground):
                slot = slots.get(pt[3])
                if slot is None:
                    if pt[3] not in self._allowed and illegal is None:
                        illegal = self._names.get(pt[3], str(pt[3]))
                elif box:
                    on_sole[slot].append((pt[6], pt[9]))
                else:
                    forces[slot] += pt[9]
        states = self._link_states(body, self._state_links, computeForwardKinematics=True)
        n_st = len(states)  # fromiter over the flattened tuples: the same doubles, half the cost
        pos = np.fromiter(chain.from_iterable([s[0] for s in states]), float, 3 * n_st)
        pos = pos.reshape(n_st, 3)
        frames = np.fromiter(chain.from_iterable([s[4] for s in states]), float, 3 * n_st)
        frames = frames.reshape(n_st, 3)
        if box:
            k = len(self._sensor_xy)
            for side, (i, pts) in enumerate(zip(range(self._sl_soles.start, self._sl_soles.stop),
                                                on_sole, strict=True)):  # fmt: skip
                if pts:
                    rot = np.array(p.getMatrixFromQuaternion(states[i][5])).reshape(3, 3)
                    forces[side * k : (side + 1) * k] = sensor_readings(
                        np.array([q for q, _ in pts]), np.array([f for _, f in pts]),
                        frames[i], rot, self._sensor_xy,
                    )  # fmt: skip
        base_pos, base_orn = self._base(body)
        nm = len(self._massive)
        com = (self._masses @ pos[:nm] + self._base_mass * np.asarray(base_pos)) / self.total_mass
        jst = self._joint_states(body, self._joints)
        js = np.fromiter(
            chain.from_iterable([(s[0], s[1], s[3]) for s in jst]), float, 3 * len(jst)
        )
        js = js.reshape(len(jst), 3)
        q, qd, tau = js[:, 0], js[:, 1], js[:, 2]
        if self.locked:
            m, n = self._movable, len(self._locked_q)
            q, qd, tau = self._locked_q.copy(), np.zeros(n), np.zeros(n)
            q[m], qd[m], tau[m] = js[:, 0], js[:, 1], js[:, 2]
        return Measurement(
            forces, frames[self._sl_pads], frames[self._sl_soles], com, np.asarray(base_pos),
            base_orn, q, qd, tau, illegal,
        )  # fmt: skip

    def imu(self) -> tuple[np.ndarray, np.ndarray]:
        c = self.client
        _, quat = c.getBasePositionAndOrientation(self.body)
        _, omega = c.getBaseVelocity(self.body)
        r = pose_matrix((0.0, 0.0, 0.0), quat) @ np.linalg.inv(self._base_local_inertial)
        return r[:3, :3], np.asarray(omega, dtype=float)
