"""The walking controller's joint targets (the mixin :class:`LegTargets`): the pelvis from the
CoM and the feet, and the whole-leg IK at every ``ik_dt`` knot, all knots at once before the walk
(:meth:`~zmpbench.robots.Robot.leg_ik_many`) or one knot at a time during it (re-planning, a
stabilizer, ``feedback.ik_limits = "clamp"``); the knots' angles joined by a cubic spline.
The rules and their reasons are :mod:`zmpbench.sim.controller`'s (items 5 and 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from zmpbench.robots import UnreachableError

#: Plan feet -> kinematics sides.
SIDES = {"left": "L", "right": "R"}


@dataclass(frozen=True)
class IKFailure:
    """Where the plan became unreachable.

    Attributes:
        time: the time of the first unreachable target [s].
        side: ``"R"`` or ``"L"``.
        message: the :class:`~zmpbench.robots.UnreachableError` text.
    """

    time: float
    side: str
    message: str


class LegTargets:
    """Mixed into :class:`~zmpbench.sim.controller.WalkingController`, whose plan, CoM spline,
    feet (:class:`~zmpbench.sim.feet.FeetPlanning`), robot and settings it reads; it sets the
    knots (``knot_times``, ``knot_q``, ``knot_pelvis``, ``knot_pelvis_rot``, ``knot_feet``,
    ``all_knot_*``), ``ik_error`` and the joint-target spline."""

    def solve_legs_at(self, knot: int, pelvis_p: np.ndarray) -> np.ndarray:
        """The 12 leg angles (right, then left) at IK knot ``knot`` for the pelvis at
        ``pelvis_p`` [m] (the knot's pelvis rotation and feet); raises ``UnreachableError``."""
        return self._solve_legs(pelvis_p, self.all_knot_rots[knot], self.all_knot_feet, knot)

    # -- pelvis and IK ------------------------------------------------------------------------
    def _pelvis_rotations(self, feet: dict[str, tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
        hx = feet["left"][1][:, :2, 0] + feet["right"][1][:, :2, 0]
        yaw = np.arctan2(hx[:, 1], hx[:, 0])
        rz = np.zeros((yaw.size, 3, 3))
        rz[:, 0, 0], rz[:, 0, 1] = np.cos(yaw), -np.sin(yaw)
        rz[:, 1, 0], rz[:, 1, 1] = np.sin(yaw), np.cos(yaw)
        rz[:, 2, 2] = 1.0
        return rz @ self.pelvis_tilt

    def _solve_legs(self, pelvis_p, pelvis_r, feet, k) -> np.ndarray:
        q = np.empty(12)
        clamped = False
        rt = pelvis_r.T
        for i, foot in enumerate(("right", "left")):
            pos, rot = feet[foot][0][k], feet[foot][1][k]
            ee = pos - rot @ np.array([self.sole_ahead, 0.0, 0.0])
            target = np.eye(4)
            target[:3, :3] = rt @ rot
            target[:3, 3] = rt @ (ee - pelvis_p)
            if self.ik_clamp:
                q[6 * i : 6 * i + 6], held = self.robot.leg_ik_clamped(SIDES[foot], target)
                clamped = clamped or held
            else:
                q[6 * i : 6 * i + 6] = self.robot.leg_ik(SIDES[foot], target)
        self.last_clamped = clamped
        return q

    def _solve_all_legs(self, pelvis, rots, feet) -> tuple[np.ndarray, UnreachableError | None]:
        """:meth:`_solve_legs` at every knot at once (``Robot.leg_ik_many``, bit for bit): the
        angles (k, 12) of the leading knots both legs reach, and the error of knot k (None if
        none), the right leg's first at a knot both miss, as the knot-by-knot loop raises."""
        rts = rots.transpose(0, 2, 1)
        ahead = np.array([self.sole_ahead, 0.0, 0.0])
        solved, errors = [], []
        for foot in ("right", "left"):
            pos, rot = feet[foot]
            ee = pos - rot @ ahead
            target = np.zeros((len(rots), 4, 4))
            target[:, :3, :3] = rts @ rot
            target[:, :3, 3] = (rts @ (ee - pelvis)[:, :, None])[:, :, 0]
            target[:, 3, 3] = 1.0
            q, exc = self.robot.leg_ik_many(SIDES[foot], target)
            solved.append(q)
            errors.append(exc)
        k = min(len(solved[0]), len(solved[1]))
        exc = errors[0] if len(solved[0]) == k else errors[1]
        return np.hstack([solved[0][:k], solved[1][:k]]), exc

    def _com_corrections(self) -> np.ndarray:
        """Pelvis offset corrections (n_samples, 3) [m] at the generator samples (com_feedback)."""
        t = self.reference.times
        feet = self.feet_poses(t)
        rots = self._pelvis_rotations(feet)
        corr = np.zeros((t.size, 3))
        others = {k: v for k, v in self.initial_pose.items() if not k.startswith(("rleg", "lleg"))}
        names = self.leg_joint_names
        for k in range(t.size):
            target = self.com_samples[k]
            for _ in range(2):
                p = target - rots[k] @ self.com_offset + corr[k]
                try:
                    q = self._solve_legs(p, rots[k], feet, k)
                except UnreachableError:
                    break
                base = np.eye(4)
                base[:3, :3], base[:3, 3] = rots[k], p
                pose = dict(others, **dict(zip(names, q, strict=True)))
                corr[k] += target - self.robot.whole_body_com(pose, base)
        return corr

    def _joint_targets(self) -> None:
        dur = float(self.phase_times[-1])
        n_knots = int(math.floor(dur / self.ik_dt + 1e-9)) + 1
        tk = np.arange(n_knots) * self.ik_dt
        feet = self.feet_poses(tk)
        rots = self._pelvis_rotations(feet)
        com = self.com_spline(tk)
        pelvis = com - np.einsum("nij,j->ni", rots, self.com_offset)
        if self.pelvis_mode == "com_feedback":
            corr = CubicSpline(self.reference.times, self._com_corrections(), axis=0)(tk)
            pelvis = pelvis + corr
        #: Every IK knot's time [s], feet and pelvis rotation over the whole plan (the online IK
        #: of a re-planning walk reads them; the feet and the pelvis turn do not depend on the CoM).
        self.all_knot_times, self.all_knot_feet, self.all_knot_rots = tk, feet, rots
        self.ik_error: IKFailure | None = None
        if self.ik_clamp:
            q = np.empty((n_knots, 12))
            for k in range(n_knots):
                try:
                    q[k] = self._solve_legs(pelvis[k], rots[k], feet, k)
                    self.ik_clamped_knots += self.last_clamped
                except UnreachableError as exc:
                    self.ik_error = IKFailure(float(tk[k]), exc.side, str(exc))
                    n_knots = k
                    break
        else:
            q, exc = self._solve_all_legs(pelvis, rots, feet)
            if exc is not None:
                n_knots = len(q)
                self.ik_error = IKFailure(float(tk[n_knots]), exc.side, str(exc))
        self.knot_times = tk[:n_knots]
        self.knot_q = q[:n_knots]
        self.knot_pelvis = pelvis[:n_knots]
        self.knot_pelvis_rot = rots[:n_knots]
        self.knot_feet = {f: (v[0][:n_knots], v[1][:n_knots]) for f, v in feet.items()}
        if n_knots >= 2:
            self._q_spline = CubicSpline(self.knot_times, self.knot_q, axis=0)
        else:
            self._q_spline = None
        #: Last time [s] the joint targets are defined.
        self.end_time = float(self.knot_times[-1]) if n_knots else 0.0
