"""The measurements of :class:`~zmpbench.sim.mujoco_world.MuJoCoWorld` (the mixin
:class:`MuJoCoSensing`): the pads' forces or the box soles' sensor readings from the contacts of
the last step, the pad and sole frames, the CoM, the joints, the IMU, and the open-loop walk's
:meth:`~zmpbench.sim.world.World.step_record`.

The contacts and their forces are those the step was computed with (as PyBullet's contact
points); the positions are the new state's (``MuJoCoWorld.step`` brings them up to date). The
normal force of each contact is its elliptic-cone normal row (= ``mj_contactForce``'s first
component). Pads: each pad's reading is its touch sensor's, the normal force of its sphere's
contacts summed by MuJoCo in C (:mod:`zmpbench.sim.mujoco_model`), its position the pad link's
origin. Box sole: the contact points and forces under each box are split onto the four
sensor positions by :func:`zmpbench.sim.sole_sensors.split_to_sensors`.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from zmpbench.sim.sole_sensors import split_to_sensors
from zmpbench.sim.world import Measurement, World


class MuJoCoSensing:
    """What a :class:`~zmpbench.sim.mujoco_world.MuJoCoWorld` reads; mixed into it, whose
    constructor sets the model, data and the index arrays read here."""

    def _pad_contacts(self) -> tuple[np.ndarray, str | None]:
        """The pads' normal forces (a view of the touch sensors' readings, pad order) and the
        first contact of a link that is not a foot's (None if none), from the contacts of the
        last step (pads sole). The feet's contact sensors count theirs: only a step with more
        contacts than they count is scanned for the link's name."""
        d = self.data
        ncon = d.ncon
        if ncon and ncon > sum(self._found.tolist()):  # builtins: cheaper than a reduction
            geom = d.contact.geom[:ncon]
            bad = geom[self._illegal[geom]]  # the ground's geoms are never bad
            if bad.size:  # (a count the sensors leave out, e.g. an inactive contact, is not)
                return self._touch, self._names[int(bad[0])]  # the first such contact's
        return self._touch, None

    def _box_contacts(self) -> tuple[np.ndarray, str | None]:
        """The four sensor readings of each box sole (the contact forces split onto the sensor
        positions) and the first contact of a link that is not a foot's (None if none)."""
        d = self.data
        ncon = d.ncon
        forces = np.zeros(self._n_pads)
        if not ncon:
            return forces, None
        con = d.contact
        geom = con.geom[:ncon]
        fn = d.efc_force[con.efc_address[:ncon]]
        robot_geom = geom.max(axis=1)  # the ground's geoms come first (world body)
        foot = self._foot[robot_geom]
        for k in range(2):
            sel = foot == k
            if sel.any():
                b = self._sole_bodies[k]
                local = (con.pos[:ncon][sel] - d.xpos[b]) @ d.xmat[b].reshape(3, 3)
                forces[4 * k : 4 * k + 4] = split_to_sensors(
                    local[:, :2], fn[sel], self._sensor_xy[k]
                )
        allowed = self._allowed[robot_geom]
        illegal = None if allowed.all() else self._names[int(robot_geom[np.argmin(allowed)])]
        return forces, illegal

    def step_record(self, rows: Any, k: int) -> tuple[Any, tuple, str | None]:
        """:meth:`World.step_record` without a :class:`Measurement`: the same numbers as
        :meth:`step` then :meth:`read`, written straight into the rows (pads sole; the box sole
        and the viewer take the generic path)."""
        if self.sole != "pads" or self._viewer is not None:
            return World.step_record(self, rows, k)
        self.step()
        pads, illegal = self._pad_contacts()
        rows.pad_f[k] = pads
        xpos = self._xpos
        xpos.take(self._pad_bodies, axis=0, out=rows.pad_p[k])
        xpos.take(self._sole_bodies, axis=0, out=rows.soles[k])
        rows.com[k] = self._subtree_com[self.root]
        if self.locked:
            rows.qa[k], rows.tau[k] = self._locked_q, 0.0
            rows.qa[k, self._movable], rows.tau[k, self._movable] = self._qpos, self._tau
        else:
            rows.qa[k], rows.tau[k] = self._qpos, self._tau
        w, x, y, z = self._qpos_all[3:7].tolist()
        return self._xipos[self.root].tolist(), (x, y, z, w), illegal

    def read(self) -> Measurement:
        if self.sole == "pads":
            pads, illegal = self._pad_contacts()
            forces = pads.copy()
        else:
            forces, illegal = self._box_contacts()
        w, x, y, z = self._qpos_all[3:7].tolist()
        xpos = self._xpos
        q, qd, tau = self._qpos.copy(), self._qvel.copy(), self._tau.copy()
        if self.locked:
            n, cols = len(self._locked_q), self._movable
            q, qd, tau = self._locked_q.copy(), np.zeros(n), np.zeros(n)
            q[cols], qd[cols], tau[cols] = self._qpos, self._qvel, self._tau
        return Measurement(
            forces, xpos.take(self._pad_bodies, axis=0), xpos.take(self._sole_bodies, axis=0),
            self._subtree_com[self.root].copy(), self._xipos[self.root].copy(), (x, y, z, w),
            q, qd, tau, illegal,
        )  # fmt: skip

    def imu(self) -> tuple[np.ndarray, np.ndarray]:
        d = self.data
        r = np.zeros(9)
        mujoco.mju_quat2Mat(r, d.qpos[3:7])
        r = r.reshape(3, 3)
        return r, r @ d.qvel[3:6]
