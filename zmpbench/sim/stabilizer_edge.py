"""Foot damping that acts only near the sole's edges (``feedback.stabilizer = "edge_damping"``).

The foot damping control of Kajita et al., "Biped walking stabilization based on linear inverted
pendulum tracking", IROS 2010 (doi:10.1109/IROS.2010.5651082), as hrpsys-base's ``rtc/Stabilizer``
implements it, ``theta' = (tau_d - tau) / D - theta / T`` per foot and axis (pitch, roll), with
the desired torque ``tau_d`` putting the foot's centre of pressure (CoP) at its *measured* place
clipped into the pads' rectangle shrunk by a margin (hrpsys' ``eefm_leg_*_margin``, the safe
region its desired ZMP is clipped into): the ankle turns only when a foot's CoP is within the
margin of an edge, towards the inside, and not at all while it is inside. No ZMP or CoM
feedback (``lipm_tracking``'s ``k1``-``k3`` layer) and the CoM command is left unchanged.

Why (``docs/simulation.md``, "The stabilizer ``edge_damping``"): with PyBullet's rigid pads and
stiff position servos there is no compliance under a flat foot, so an ankle offset turns the whole
body about the ankle, and the sensed CoP answers at once with the body's angular acceleration,
``F q = m g h phi - I_a phi''`` (``phi`` the lean, ``I_a`` the body's inertia about the ankle
axis). Through the damping law ``phi' = F LPF(q - q_d) / D`` (a first-order filter ``tau_f`` on
the sensed wrench) the loop's gain at high frequency is ``I_a / (D tau_f)`` (times ``1 + k3`` with
``lipm_tracking``'s ZMP feedback), where the servos', the 5 ms IK knots' and the filter's lags
are: at or above 1 the loop is unstable. ``lipm_tracking`` (``D = 9.86 N m s/rad``,
``tau_f = 30 ms``, ``I_a = 0.41 kg m^2``) has 1.16 (the growing rocking on flat; 0.29 at its
20x D, which walks flat, and 5.8 at 1x, which falls at 4.6 s). Below 1, every CoP excursion of the
rigid contact (a 10 Hz rocking, a landing) still moves the body, as jerk. A foot resting on one
edge (two pads loaded) is a different plant: it turns about that edge with its own small inertia,
so the ankle turns the *foot*, not the body, until its other pads touch. That is the event the
open-loop walks miss the targets on (a foot landing on an edge or a corner after a slope change
and rocking between its edges).

Gains from the robot's figures, the same on every terrain:

* ``D = DAMPING_INERTIAS * I_a / tau_f`` with :data:`DAMPING_INERTIAS` = 2: the high-frequency
  loop gain is 0.5 (a gain margin of 2) while a flat foot's CoP is in the band; ``I_a``
  (:func:`ankle_inertia`) from the model's links in the crouch pose (HOAP-2: 0.41 kg m^2, 45 %
  above ``m h^2``: the other leg and the arms sit off the stance ankle's axis), ``tau_f`` =
  :attr:`EdgeDampingStabilizer.WRENCH_FILTER_S` = 30 ms (HOAP-2: D = 27.3 N m s/rad). At the
  bound itself (1, D = 13.6) a foot turns off its edge twice as fast: better on the slopes up,
  but one walk that meets the targets open loop no longer does (``docs/simulation.md``);
* ``T`` = hrpsys' 1.5 s Froude-scaled (as ``lipm_tracking``: 0.81 s), the offsets' relaxation;
* the margin :data:`EDGE_MARGIN_FRACTION` of the pads' smaller half-size (HOAP-2: 25 mm, so 8.3 mm).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from zmpbench.errors import ParameterError
from zmpbench.sim.stabilizer import register_stabilizer
from zmpbench.sim.stabilizer_lipm import LOADED_N, LipmTrackingStabilizer, scaled_gains

#: ``D tau_f / I_a``: the damping as a multiple of the body's inertia about the stance ankle's
#: roll axis over the wrench filter's time constant (the flat foot's loop gain at high frequency
#: is its inverse; the bound is 1).
DAMPING_INERTIAS = 2.0
#: The dead band's width as a fraction of the pads' smaller half-size (the rectangle's inner part
#: where the ankles do not move is the pads' rectangle shrunk by it on every side).
EDGE_MARGIN_FRACTION = 1.0 / 3.0


def ankle_inertia(robot: Any, side: str = "L") -> float:
    """The inertia [kg m^2] of everything but the ``side`` foot about that foot's ankle roll
    axis, in the robot's crouch pose (the walk's initial pose): the body a flat stance foot's
    ankle offset turns (each link's ``m d^2`` plus its own inertia about the axis)."""
    pose = robot.crouch_pose()
    poses = robot.link_poses(pose)
    foot = set(robot.foot_links(side))
    ankle = next(lk for lk in robot.links if lk.joint == robot.leg_joint_names(side)[-1])
    frame = poses[ankle.name]
    point, axis = frame[:3, 3], frame[:3, 0]
    total = 0.0
    for lk in robot.links:
        if lk.name in foot or lk.mass <= 0.0:
            continue
        t = poses[lk.name]
        arm = t[:3, :3] @ np.asarray(lk.com, dtype=float) + t[:3, 3] - point
        arm = arm - (arm @ axis) * axis
        own = t[:3, :3] @ lk.inertia.matrix() @ t[:3, :3].T
        total += lk.mass * float(arm @ arm) + float(axis @ own @ axis)
    return total


def edge_gains(robot: Any, com_height: float, gravity: float, filter_s: float) -> dict[str, float]:
    """``damping`` D [N m s/rad], ``time_constant`` T [s], ``inertia`` I_a [kg m^2] and
    ``margin`` [m] of the law (module docstring) for ``robot`` at LIPM height ``com_height``
    [m] with the wrench filter ``filter_s`` [s]."""
    if not (isinstance(filter_s, (int, float)) and math.isfinite(filter_s) and filter_s > 0.0):
        raise ParameterError("filter_s", filter_s, "a positive finite number")
    base = scaled_gains(float(robot.total_mass), com_height, gravity)  # checks the figures
    inertia = ankle_inertia(robot)
    half = np.abs(np.asarray(robot.sole.pad_offsets, dtype=float)).max(axis=0)
    return {
        "damping": DAMPING_INERTIAS * inertia / filter_s,
        "time_constant": base["time_constant"],
        "inertia": inertia,
        "margin": EDGE_MARGIN_FRACTION * float(half.min()),
    }


@register_stabilizer
class EdgeDampingStabilizer(LipmTrackingStabilizer):
    """Foot damping with a dead band inside the pads' rectangle (module docstring).

    Each foot's force and first moments about its pads' centre, in its frame (x from its rear
    pads to its front pads), are filtered at the physics rate (``observe``, first order,
    :attr:`WRENCH_FILTER_S`). At each IK knot (step ``h``), per loaded foot, its CoP ``q`` (the
    moments over the force) and its goal ``g = clip(q, -(half - margin), half - margin)``:
    ``pitch' = F (g - q)_x / D - pitch / T``, ``roll' = -F (g - q)_y / D - roll / T`` (explicit
    Euler; a positive pitch turns the toe down, a positive roll lifts the +y edge, so the foot
    yields to the pressure on its edge); an unloaded foot's angles relax with ``T``.
    :meth:`leg_offsets` adds them to the ankles' pitch and roll. The CoM command passes
    unchanged; the estimate is not read.
    """

    name = "edge_damping"
    needs_estimate = False
    #: The sensed wrench's filter [s], ``lipm_tracking``'s (measured: 10 ms, so D three times as
    #: large for the same loop gain, turned a foot off its edge more slowly: docs/simulation.md).
    WRENCH_FILTER_S = 0.03

    def __init__(self) -> None:
        super().__init__()
        self._inner: tuple[float, float] | None = None
        self._t_knot: float | None = None

    def attach(self, robot: Any, pose_com: Any) -> None:
        if not math.isfinite(self._height):
            raise ParameterError("stabilizer", self.name, "bound to a model (bind) before attach")
        self.gains = edge_gains(robot, self._height, self._gravity, self.WRENCH_FILTER_S)
        off = np.asarray(robot.sole.pad_offsets, dtype=float)
        self._half = np.abs(off).max(axis=0)
        self._front, self._left = off[:, 0] > 0.0, off[:, 1] > 0.0
        margin = self.gains["margin"]
        self._inner = (float(self._half[0]) - margin, float(self._half[1]) - margin)
        self._pose_com = pose_com

    def correct(self, t: float, com: np.ndarray, estimate: Any) -> np.ndarray:
        if self.gains is None or self._inner is None:
            raise ParameterError("stabilizer", self.name, "attached to a walk (attach) before use")
        t = float(t)
        if self._t_knot is None or t <= self._t_knot + 1e-12:  # the first knot, or one again
            self._t_knot = t if self._t_knot is None else self._t_knot
            return np.asarray(com, dtype=float)
        h, self._t_knot = t - self._t_knot, t
        if self._t_obs is not None:
            self.step(h)
        return np.asarray(com, dtype=float)

    def _filter_pads(self, pad_forces, pad_positions, a: float) -> None:
        """Each foot's force and first moments about its pads' centre along the sole's own
        axes (3-D: x from the rear pads' mean to the front pads', y from the right pads' to the
        left pads' made normal to x), filtered by ``a``. Not the horizontal projection
        ``lipm_tracking`` uses: on a slope the dead band is the sole's own rectangle."""
        f = np.asarray(pad_forces, dtype=float)
        pos = np.asarray(pad_positions, dtype=float)
        n = f.size // 2
        for i, lo in ((1, 0), (0, n)):  # pads: left foot first; rows: right, then left
            ff, pp = f[lo : lo + n], pos[lo : lo + n]
            centre = pp.mean(axis=0)
            ax = pp[self._front].mean(axis=0) - pp[~self._front].mean(axis=0)
            ax = ax / np.linalg.norm(ax)
            ay = pp[self._left].mean(axis=0) - pp[~self._left].mean(axis=0)
            ay = ay - (ay @ ax) * ax
            ay = ay / np.linalg.norm(ay)
            rel = pp - centre
            wrench = np.array([ff.sum(), ff @ (rel @ ax), ff @ (rel @ ay)])
            self._wrench[i] = self._wrench[i] + a * (wrench - self._wrench[i])
            self._frames[i] = (centre, ax, ay)

    def step(self, h: float) -> None:
        """One Euler step ``h`` [s] of both feet's law from the filtered wrenches."""
        d, tc = self.gains["damping"], self.gains["time_constant"]
        hx, hy = self._inner
        for i in (0, 1):
            t0, t1 = self.theta[i].tolist()
            force, m0, m1 = self._wrench[i].tolist()
            if force <= LOADED_N or self._frames[i] is None:
                self.theta[i] = [t0 - h * t0 / tc, t1 - h * t1 / tc]
                continue
            qx, qy = m0 / force, m1 / force  # the CoP about the pads' centre, foot axes
            e0 = force * (min(max(qx, -hx), hx) - qx)  # tau_d - tau, as first moments
            e1 = force * (min(max(qy, -hy), hy) - qy)
            self.theta[i] = [t0 + h * (e0 / d - t0 / tc), t1 + h * (-e1 / d - t1 / tc)]
