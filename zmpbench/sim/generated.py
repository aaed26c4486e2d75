"""What the walking controller takes from a generator besides the CoM (the generator's
``capabilities``): the footsteps it chose and the CoM height it planned.

* ``chooses_footsteps``: the generator runs once, in the first step's T frame, on the whole
  reference; :func:`chosen_plan` puts its footsteps (in T) into the world as the walk's plan,
  so the feet (:class:`~zmpbench.sim.feet.FeetPlanning`) swing to and land where it said, and the
  walk's ZMP reference and support polygons become those of its footsteps.
* ``varies_height``: the CoM target's height is the generator's (above each segment's T origin)
  instead of the controller's :func:`~zmpbench.sim.com_height.com_height_schedule`, and the
  "ZMP shift from vertical CoM motion" (:func:`planned_height_zmp_error`) is the exact point-mass
  ZMP of the commanded CoM minus the generator's own model ZMP: what is left of the vertical
  motion's effect once the generator has accounted for it. It is evaluated at the generator's
  samples (its horizontal states with the commanded height's value and acceleration), so the
  horizontal interpolation to the physics rate, common to every generator, is not counted.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from zmpbench.frames import Frame
from zmpbench.plan import Footstep, FootstepPlan
from zmpbench.trajectory import Trajectory


def chosen_plan(plan: FootstepPlan, local: Trajectory, frame: Frame) -> FootstepPlan:
    """``plan`` with the footsteps of ``local`` (a trajectory computed in ``frame``) in the
    world: positions through ``frame``, yaws turned by its yaw; timing and feet kept."""
    steps = []
    for f in local.footsteps:
        p = frame.to_world(np.asarray(f.position, dtype=float)[None, :])[0]
        steps.append(Footstep(f.foot, tuple(float(v) for v in p), f.yaw + frame.yaw, f.roll,
                              f.pitch))  # fmt: skip
    return dataclasses.replace(plan, footsteps=tuple(steps))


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
