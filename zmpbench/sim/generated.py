"""What the walking controller takes from a generator besides the CoM (the generator's
``capabilities``): the footsteps it chose and the CoM height it planned.

* ``chooses_footsteps``: the generator runs once, in the first step's T frame, on the whole
  reference; :func:`chosen_plan` puts its footsteps (in T) into the world as the walk's plan,
  so the feet (:class:`~zmpbench.sim.feet.FeetPlanning`) swing to and land where it said, and the
  walk's ZMP reference and support polygons become those of its footsteps. Re-planning
  (``feedback.mode = "replan"``), a swing lifting off before the next tick lands on this tick's
  footstep (:func:`move_unlifted_footsteps`): its landing is the last plan's before its lift-off,
  fixed from then on (the generator may still move it until it lands), and the ZMP reference and
  support polygons follow.
* ``varies_height``: the CoM target's height is the generator's (above each segment's T origin)
  instead of the controller's :func:`~zmpbench.sim.controller.com_height_schedule`, and the
  "ZMP shift from vertical CoM motion" (:func:`planned_height_zmp_error`) is the exact point-mass
  ZMP of the commanded CoM minus the generator's own model ZMP: what is left of the vertical
  motion's effect once the generator has accounted for it. It is evaluated at the generator's
  samples (its horizontal states with the commanded height's value and acceleration), so the
  horizontal interpolation to the physics rate, common to every generator, is not counted.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from zmpbench.frames import Frame
from zmpbench.plan import Footstep, FootstepPlan
from zmpbench.trajectory import Trajectory

#: Smallest horizontal move [m] of a footstep that re-plans the feet (below: round-off).
FOOTSTEP_MOVE_TOL = 1e-9


def footsteps_in_world(footsteps, frame: Frame) -> tuple[Footstep, ...]:  # noqa: ANN001
    """``footsteps`` (in ``frame``) in the world: positions through ``frame``, yaws turned by
    its yaw."""
    out = []
    for f in footsteps:
        p = frame.to_world(np.asarray(f.position, dtype=float)[None, :])[0]
        out.append(Footstep(f.foot, tuple(float(v) for v in p), f.yaw + frame.yaw, f.roll,
                            f.pitch))  # fmt: skip
    return tuple(out)


def chosen_plan(plan: FootstepPlan, local: Trajectory, frame: Frame) -> FootstepPlan:
    """``plan`` with the footsteps of ``local`` (a trajectory computed in ``frame``) in the
    world (:func:`footsteps_in_world`); timing and feet kept."""
    return dataclasses.replace(plan, footsteps=footsteps_in_world(local.footsteps, frame))


def move_unlifted_footsteps(ctrl: Any, footsteps, frame: Frame, t: float, until: float) -> int:  # noqa: ANN001
    """Move the walking controller ``ctrl``'s swings that lift off in ``(t, until]`` [s] (the
    next generator tick: the last plan before the lift-off decides) to the generator's latest
    ``footsteps`` (in ``frame``); returns how many footsteps moved.

    The controller's plan gets those footsteps (their feet, timing, yaws and heights are the
    plan's: only x and y move), its ZMP reference and support polygons are rebuilt from it, and
    the feet of every IK knot from ``t`` on are computed again (the knots before ``t``, and the
    swings already in the air, do not change: a swing's landing is fixed at its lift-off)."""
    new = footsteps_in_world(footsteps, frame)
    fs = list(ctrl.plan.footsteps)
    if len(new) != len(fs):
        raise ValueError(f"{len(new)} footsteps for a plan of {len(fs)}")
    b = ctrl.phase_times
    moved = 0
    for i in range(2, len(fs)):
        lift = float(b[2 * (i - 2) + 2])
        d = np.hypot(new[i].position[0] - fs[i].position[0], new[i].position[1] - fs[i].position[1])
        if t + 1e-9 < lift <= until + 1e-9 and d > FOOTSTEP_MOVE_TOL:
            f = fs[i]
            fs[i] = dataclasses.replace(f, position=(new[i].position[0], new[i].position[1],
                                                     f.position[2]))  # fmt: skip
            moved += 1
    if moved:
        ctrl.replace_plan(dataclasses.replace(ctrl.plan, footsteps=tuple(fs)), t)
    return moved


def planned_height_zmp_error(
    t: np.ndarray, height: np.ndarray, trajectory: Trajectory, gravity: float
) -> np.ndarray:
    """ZMP shift (n, 2) [m] at times ``t`` that the commanded height adds to the generator's
    own model ZMP: at each generator sample, the exact point-mass ZMP of the generator's
    horizontal state with the commanded height and vertical acceleration (``height`` (k, 3):
    the controller's height spline's value and second derivative at the samples, and its first
    derivative unused) over the support height under the reference ZMP, minus the generator's
    model ZMP; linearly interpolated to ``t``. Zero when the commanded height is the
    generator's (its model is this exact ZMP); on flat ground at constant height, zero."""
    ref = trajectory.reference
    times = np.asarray(ref.times)
    c, a = trajectory.com, trajectory.com_acceleration
    lever = (height[:, 0] - np.asarray(ref.support_heights)) / (height[:, 2] + gravity)
    shift = c - lever[:, None] * a - trajectory.zmp
    return np.column_stack([np.interp(t, times, shift[:, i]) for i in range(2)])
