"""The CoM height the walking controller commands above the terrain, and the walking height H.

**CoM height on uneven terrain** (:func:`com_height_schedule`, used by
:class:`~zmpbench.sim.controller.WalkingController`). In double support ``j`` the CoM target is ``H``
above the *lower* of the two feet plus ``com_rise_fraction`` (default 0.35) of their height
difference, constant; during single support it passes to the next double support's level by a
quintic ``10u^3 - 15u^4 + 6u^5`` over the first ``com_blend_share`` (default all) of the SSP
(zero vertical speed and acceleration at both ends). Why: at lift-off the CoM is 0.80-0.84 of
the way to the new support foot; with the CoM ``H`` above that foot the rear leg cannot reach
its own (hip-ankle distance > 0.2 m) on 30 mm / 125 mm stairs or a 10 deg upslope, and going
down the rear ankle passes -60 deg; fractions 0.15-0.35 keep every static double support of
the paper's terrains reachable (:func:`zmpbench.terrain.footsteps.pair_reachable`). With the
heel-off below, 0.35 leaves the most room over whole walks (0.25 and 0.3 leave the swing
leg's ankle roll out of range on the stairs or the 15 deg upslope without the CoM lift). Its
effect on the ZMP is measured by :meth:`WalkingController.vertical_zmp_error`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from zmpbench.checks import in_range
from zmpbench.errors import ParameterError
from zmpbench.plan import FootstepPlan
from zmpbench.robots import get_robot
from zmpbench.sim.settings import ComHeightSettings

#: Share of the feet's height difference the CoM target has risen in double support (module
#: docstring): 0 = H above the lower foot, 1 = above the higher (``ComHeightSettings``).
DEFAULT_COM_RISE_FRACTION = ComHeightSettings().rise_fraction


def com_height_schedule(
    plan: FootstepPlan,
    t: np.ndarray,
    rise_fraction: float = DEFAULT_COM_RISE_FRACTION,
    blend_share: float = 1.0,
    up_lift: float = 0.0,
    down_lift: float = 0.0,
) -> np.ndarray:
    """The level [m] the CoM target is ``H`` above, at times ``t`` [s] (module docstring).

    Double support ``j`` (feet ``footsteps[j]`` and ``footsteps[j + 1]``):
    ``min(z_j, z_j+1) + rise_fraction * |z_j+1 - z_j|``; single support ``j`` blends level ``j``
    into level ``j + 1`` by the quintic ``10u^3 - 15u^4 + 6u^5`` over the first ``blend_share``
    of the SSP (``u`` its phase there), and, if swing ``j`` lands higher than it lifts off, adds
    ``up_lift * sin^2(pi v)`` [m] (``v`` the SSP's phase: zero with zero speed at lift-off and
    landing); ``down_lift`` the same for a swing landing lower. Flat ground: the ground height
    everywhere.
    """
    beta = in_range("com_rise_fraction", rise_fraction, 0.0, 1.0, error=ParameterError)
    share = in_range("com_blend_share", blend_share, 0.0, 1.0, low_open=True, error=ParameterError)
    lift = in_range("swing_up_com_lift", up_lift, 0.0, 0.05, error=ParameterError)
    drop_lift = in_range("swing_down_com_lift", down_lift, 0.0, 0.05, error=ParameterError)
    t = np.asarray(t, dtype=float)
    z = [f.position[2] for f in plan.footsteps]
    levels = [min(z[j], z[j + 1]) + beta * abs(z[j + 1] - z[j]) for j in range(plan.n_swings + 1)]
    b = plan.phase_times()
    out = np.full(t.shape, levels[0])
    for j in range(plan.n_swings):
        t0, t1 = float(b[2 * j + 2]), float(b[2 * j + 3])
        u = np.clip((t - t0) / (share * (t1 - t0)), 0.0, 1.0)
        q = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
        m = t >= t0
        out[m] = levels[j] + (levels[j + 1] - levels[j]) * q[m]
        extra = lift if z[j + 2] > z[j] + 1e-9 else drop_lift if z[j + 2] < z[j] - 1e-9 else 0.0
        if extra > 0.0:
            during = (t >= t0) & (t <= t1)
            out[during] += extra * np.sin(math.pi * (t[during] - t0) / (t1 - t0)) ** 2
    return out


def walking_com_height(
    pose: Mapping[str, float] | None = None, robot: Any = None
) -> tuple[float, np.ndarray, np.ndarray]:
    """``(H, offset, tilt)`` of a standing pose of ``robot`` (default HOAP-2): see
    :meth:`zmpbench.robots.Robot.walking_com_height` (HOAP-2's crouch: H = 0.2363 m)."""
    return (get_robot() if robot is None else robot).walking_com_height(pose)
