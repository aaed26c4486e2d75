"""Stepping to recover while re-planning (``feedback.stepping = "capture_point"``): the next
landing moves by the capture point's error that the ankle cannot take, grown to the landing.

At each generator tick the loop gives :meth:`Stepping.decide` the capture point's error
``e = (c - c_pose) + (v - v_cmd) / omega``: the estimated CoM minus the robot model's CoM of the
commanded pose (the re-plan's tracking error), and the estimated minus the commanded velocity
over ``omega = sqrt(g / H)``. The part of ``e`` beyond what the ankle can take (a dead band of
``feedback.step_deadband`` per axis of the stance sole) grows as ``e^(omega T)`` until the landing
``T`` later while the ZMP stays on the edge (``xi' = omega (xi - p)``), so the landing and every
later footstep move by that excess times ``e^(omega T)`` (the capture point's step adjustment of
Englsberger et al., "Three-dimensional bipedal walking control based on divergent component of
motion", IEEE T-RO 31 (2015), with the plan's timing), held within the robot's footstep region
from the stance foot (:meth:`~zmpbench.robots.Robot.footstep_region`). A landing is no longer
moved in its last ``feedback.step_cutoff`` seconds. The re-planning generator then plans on the
moved footsteps (:attr:`Stepping.reference`, a new ZMP reference and support polygons); the feet
(:meth:`Stepping.offset`) follow: a foot in the air glides to its moved landing along a
minimum-jerk blend from the tick that moved it (or its lift-off) to its planned landing time, so
its commanded position stays continuous with a continuous velocity; a foot on the ground does
not move. The step timing stays the plan's (``docs/robustness.md``: what one step can add then).

All of it is plain data (the loop's snapshots copy it).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from zmpbench.reference import zmp_reference

#: A landing move below this [m] is not made (the MPC's re-plan takes it; fewer new sessions).
MIN_MOVE_M = 1e-3


def min_jerk(x: float) -> float:
    """``10 x^3 - 15 x^4 + 6 x^5`` on [0, 1] (0 and 1 outside): zero velocity and acceleration
    at both ends."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


@dataclass(frozen=True)
class StepMove:
    """One decision: at ``t`` [s], footstep ``step`` (an index of ``plan.footsteps``) and every
    later one moved by ``delta`` (world x, y) [m]."""

    t: float
    step: int
    delta: tuple[float, float]


class Stepping:
    """The footsteps moved during one walk (module docstring).

    Args:
        ctrl: the :class:`~zmpbench.sim.controller.WalkingController` (read, never changed).
        deadband: the capture point's error [m] per axis of the stance sole that the ankle takes.
        cutoff: a landing this close [s] is not moved any more.
    """

    def __init__(self, ctrl: Any, deadband: float, cutoff: float, room: float = 1.0) -> None:
        self.ctrl = ctrl
        self.room = float(room)
        self.deadband, self.cutoff = float(deadband), float(cutoff)
        self.omega = math.sqrt(ctrl.model.gravity / ctrl.com_height)
        self.plan = ctrl.plan
        #: What the re-planning generator plans from (the moved footsteps' reference).
        self.reference = ctrl.generator_reference
        #: Increases at each move (the re-planning sessions are rebuilt).
        self.version = 0
        self.moves: list[StepMove] = []
        #: Whether the capture point's error has left the dead band (from then on the generator
        #: re-plans from the estimated velocity)
        self.disturbed = False
        fs = ctrl.plan.footsteps
        b = ctrl.plan.phase_times()
        n = len(fs)
        self._lift = [-math.inf, -math.inf] + [float(b[2 * (i - 2) + 2]) for i in range(2, n)]
        self._land = [-math.inf, -math.inf] + [float(b[2 * (i - 2) + 3]) for i in range(2, n)]
        self._foot = [f.foot for f in fs]
        self._region = ctrl.robot.footstep_region()

    # -- the feet ------------------------------------------------------------------------------
    def total(self, i: int) -> np.ndarray:
        """How far footstep ``i`` has moved so far (world x, y) [m]."""
        out = np.zeros(2)
        for m in self.moves:
            if m.step <= i:
                out += m.delta
        return out

    def offset(self, foot: str, t: float) -> np.ndarray:
        """How far ``foot``'s commanded sole is from the plan's at ``t`` (world x, y) [m]."""
        if not self.moves:
            return np.zeros(2)
        idx = [i for i, f in enumerate(self._foot) if f == foot]
        cur = idx[0]
        for i in idx:
            if self._lift[i] <= t:
                cur = i
        if cur < 2 or t >= self._land[cur]:
            return self.total(cur)
        prev = max(i for i in idx if i < cur)
        out = self.total(prev)
        lift, land = self._lift[cur], self._land[cur]
        for m in self.moves:
            if prev < m.step <= cur:
                start = max(m.t, lift)
                out = out + np.asarray(m.delta) * min_jerk((t - start) / (land - start))
        return out

    # -- deciding ------------------------------------------------------------------------------
    def next_landing(self, t: float) -> int | None:
        """The footstep that lands next after ``t``, if it may still move (None if not)."""
        for i in range(2, len(self._land)):
            if self._land[i] > t:
                in_air = self._lift[i] <= t  # not in double support: the stance switch's
                return i if in_air and self._land[i] - t >= self.cutoff else None  # velocity jump
        return None

    def decide(self, t: float, error: np.ndarray) -> bool:
        """Move the next landing (and every later footstep) for the capture point's ``error``
        (world x, y) [m] at ``t`` [s]; returns whether it moved."""
        i = self.next_landing(t)
        if i is None:
            return False
        fs = self.plan.footsteps
        stance = fs[i - 1]
        c, s = math.cos(stance.yaw), math.sin(stance.yaw)
        local = np.array([c * error[0] + s * error[1], -s * error[0] + c * error[1]])
        excess = np.sign(local) * np.maximum(np.abs(local) - self.deadband, 0.0)
        if not excess.any():
            return False
        self.disturbed = True
        grow = math.exp(self.omega * (self._land[i] - t))
        side = 1.0 if fs[i].foot == "left" else -1.0  # the region's y towards the swing side
        rel = np.array([
            c * (fs[i].position[0] - stance.position[0]) + s * (fs[i].position[1] - stance.position[1]),
            -s * (fs[i].position[0] - stance.position[0]) + c * (fs[i].position[1] - stance.position[1]),
        ])  # fmt: skip
        want = rel + excess * grow
        plan_rel = self._planned_rel(i)
        k = self.room
        lo_x, hi_x = (plan_rel[0] + k * (b - plan_rel[0]) for b in self._region.x)
        py = side * plan_rel[1]
        lo_y, hi_y = (py + k * (b - py) for b in self._region.y)
        want[0] = min(max(want[0], lo_x), hi_x)
        want[1] = side * min(max(side * want[1], lo_y), hi_y)
        d_local = want - rel
        if math.hypot(*d_local) < MIN_MOVE_M:
            return False
        delta = (c * d_local[0] - s * d_local[1], s * d_local[0] + c * d_local[1])
        self.moves.append(StepMove(float(t), i, (float(delta[0]), float(delta[1]))))
        moved = [
            dataclasses.replace(f, position=(f.position[0] + delta[0], f.position[1] + delta[1],
                                             f.position[2])) if j >= i else f
            for j, f in enumerate(fs)
        ]  # fmt: skip
        self.plan = dataclasses.replace(self.plan, footsteps=tuple(moved))
        ctrl = self.ctrl
        self.reference = zmp_reference(self.plan, ctrl.generator_dt, ctrl.reference.shape)
        self.version += 1
        return True

    def _planned_rel(self, i: int) -> np.ndarray:
        """Footstep ``i`` of the plan relative to its stance ``i - 1``, in the stance frame."""
        fs = self.ctrl.plan.footsteps
        st, f = fs[i - 1], fs[i]
        c, s = math.cos(st.yaw), math.sin(st.yaw)
        dx, dy = f.position[0] - st.position[0], f.position[1] - st.position[1]
        return np.array([c * dx + s * dy, -s * dx + c * dy])

    def largest_move(self) -> float:
        """The largest distance [m] any footstep moved in the walk (0 if none)."""
        n = len(self._foot)
        return max((float(np.hypot(*self.total(i))) for i in range(n)), default=0.0)
