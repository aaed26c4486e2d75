"""Kajita et al. 2010's stabilizer: ZMP feedback on the LIPM tracking error, realised by foot
damping control at the ankles (``feedback.stabilizer = "lipm_tracking"``).

Source: S. Kajita, M. Morisawa, K. Miura, S. Nakaoka, K. Harada, K. Kaneko, F. Kanehiro,
K. Yokoi, "Biped walking stabilization based on linear inverted pendulum tracking", IROS 2010
(doi:10.1109/IROS.2010.5651082), as hrpsys-base implements it (``rtc/Stabilizer``):

* **ZMP feedback**: ``p_d = p_ref + k1 (c_ref - c) + k2 (c_ref' - c') + k3 (p_ref - p)``; hrpsys'
  defaults ``k1 = -1.41429 * 0.9``, ``k2 = -0.404082 * 0.9``, ``k3 = -0.18 * 0.9`` are for an
  HRP-class robot. They satisfy ``k2 = k1 / omega`` with ``omega = sqrt(9.8 / 0.8) = 3.5 1/s``
  (a CoM 0.8 m high): the first two terms are DCM feedback ``k1 (xi_ref - xi)``,
  ``xi = c + c'/omega``. With the ZMP following ``p_d`` the error obeys
  ``e'' = omega^2 (e + (k1 e + k2 e') / (1 + k3))``, poles ``-omega`` and
  ``-omega (|k1| / (1 + k3) - 1)`` (``-0.52 omega`` with the 0.9 factor): the law in units of
  ``omega``. For HOAP-2 we keep that dimensionless law: ``k1``, ``k3`` as published and
  ``k2 = k1 / omega`` with the walk's ``omega = sqrt(g / H)`` (6.45 1/s: ``k2 = -0.197 s``).
* **Foot damping control** (one per foot, pitch and roll): ``theta' = (tau_d - tau) / D -
  theta / T``, the ankle turned by ``theta`` on top of the IK; ``tau`` from the foot's four force
  sensors about its centre, ``tau_d`` the torque that puts the foot's centre of pressure at its
  desired point. hrpsys' ``D = 100 N m s/rad``, ``T = 1.5 s`` are for HRP-2 (58 kg, CoM 0.8 m);
  scaled by Froude similarity (torque ~ m g H, time ~ 1/omega): ``D = 100 * (m g H / omega) /
  (58 * 9.8 * 0.8 / 3.5)`` (HOAP-2, 7.12 kg: 1.97 N m s/rad), ``T = 1.5 s * 3.5 / omega``
  (0.81 s). The damping used is :data:`DAMPING_FACTOR` = 5 times that scaled D (9.86 N m s/rad),
  a measured departure: the scaled D leaves HOAP-2's ankles too compliant for PyBullet's rigid
  pads and stiff servos (the paper walk falls at 4.6 s).

Mapping to HOAP-2's position-controlled loop (each stated in :class:`LipmTrackingStabilizer`):
the CoM command is left unchanged; ``c`` is the estimated CoM minus the model CoM of the
commanded pose (the tracking error, so that the fixed CoM-pelvis offset's bias is not fed back,
as re-planning does), ``c'`` its filtered difference; ``p_ref`` the command's LIPM ZMP shifted by
the same bias; the desired centre of pressure of a foot is ``p_d`` when it is the only loaded
foot, its pads' centre plus ``p_d - p_ref`` when both are loaded (hrpsys distributes by the
reference's ratio; the feet's force split is left to the plan), each projected on its pads'
rectangle (the set of reachable centres of pressure). An unloaded foot's angles relax with ``T``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from zmpbench.errors import ParameterError
from zmpbench.sim.stabilizer import Stabilizer, register_stabilizer

#: hrpsys-base's Stabilizer defaults (Kajita et al. 2010): ZMP feedback gains, and the reference
#: robot they are for (HRP-2: mass [kg], CoM height [m], gravity [m/s^2]).
HRPSYS_K1 = -1.41429 * 0.9
HRPSYS_K2 = -0.404082 * 0.9
HRPSYS_K3 = -0.18 * 0.9
HRPSYS_DAMPING = 100.0  # D [N m s/rad]
HRPSYS_TIME_CONSTANT = 1.5  # T [s]
HRPSYS_MASS, HRPSYS_HEIGHT, HRPSYS_GRAVITY = 58.0, 0.8, 9.8
#: The damping D used, as a multiple of the Froude-scaled hrpsys value (measured, not derived: at
#: 1x, 1.97 N m s/rad, HOAP-2's ankles are so compliant that the paper walk with convolution_sum
#: drifts and falls at 4.6 s (ankle pitch 0.07 rad, CoM 8 mm behind its model; 6.4 s from the
#: ground-truth CoM); at 5x, 9.9 N m s/rad, the ankles stay within 6 mrad and the CoM within 1 mm).
DAMPING_FACTOR = 5.0
#: A foot counts as loaded above this total force [N].
LOADED_N = 1.0


def hrpsys_omega() -> float:
    """The LIPM omega [1/s] of the reference robot hrpsys' defaults are for."""
    return math.sqrt(HRPSYS_GRAVITY / HRPSYS_HEIGHT)


def scaled_gains(mass: float, com_height: float, gravity: float) -> dict[str, float]:
    """The law's gains for a robot of ``mass`` [kg], LIPM height ``com_height`` [m] (module
    docstring): ``k1``, ``k2`` [s], ``k3``, ``damping`` D [N m s/rad], ``time_constant`` T [s]."""
    for name, v in (("mass", mass), ("com_height", com_height), ("gravity", gravity)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
            raise ParameterError(name, v, "a positive finite number")
    omega = math.sqrt(gravity / com_height)
    w_ref = hrpsys_omega()
    torque_time = mass * gravity * com_height / omega
    ref_torque_time = HRPSYS_MASS * HRPSYS_GRAVITY * HRPSYS_HEIGHT / w_ref
    return {
        "omega": omega,
        "k1": HRPSYS_K1,
        "k2": HRPSYS_K1 / omega,
        "k3": HRPSYS_K3,
        "damping": DAMPING_FACTOR * HRPSYS_DAMPING * torque_time / ref_torque_time,
        "time_constant": HRPSYS_TIME_CONSTANT * w_ref / omega,
    }


@register_stabilizer
class LipmTrackingStabilizer(Stabilizer):
    """Kajita et al. 2010's ZMP feedback with foot damping control (module docstring).

    At each IK knot (step ``h``), from the estimate made one physics step before it:

    * tracking error ``e = c_est - c_model`` (model CoM of the commanded pose at the estimate's
      time, :meth:`attach`), ``e'`` its backward difference filtered with ``VELOCITY_FILTER_S``;
    * ``p_ref = x*(t1) - x*''(t1) / omega^2 + (c_model - x*(t1))``, the command's LIPM ZMP at the
      estimate's knot ``t1`` (central second difference) with the model's bias;
    * ``delta = p_d - p_ref = -k1 e - k2 e' + k3 (p_ref - p)`` with ``p`` the sensors' ZMP;
    * per foot, the desired centre of pressure ``q_d`` (module docstring) and, in the foot's
      frame (x forward from its rear pads to its front pads), the pitch and roll of the damping
      law: ``pitch' = F (q_d - q)_x / D - pitch / T``, ``roll' = -F (q_d - q)_y / D - roll / T``
      (a positive ankle pitch turns the toe down and moves the centre of pressure forward; a
      positive roll lifts the +y edge), explicit Euler over ``h``;
    * :meth:`leg_offsets` adds (pitch, roll) to each leg's ankle pitch and roll joints.

    Without an estimate, or with no loaded sensor, the angles are held.
    """

    name = "lipm_tracking"
    observes_pads = True
    #: Time constant [s] of the filter on the tracking error's difference (10 IK periods, about
    #: 1 / (3 omega)); the difference is not taken across a change of the estimator's stance foot
    #: (its CoM re-anchors on the other sole there: a step of up to mm in one knot).
    VELOCITY_FILTER_S = 0.05
    #: Time constant [s] of the first-order filter on each foot's force and moment (the force
    #: sensors' reading, one sample per IK knot: rigid pads' contact forces are impulsive at 1 kHz).
    WRENCH_FILTER_S = 0.03
    #: Column of the ankle pitch and roll in one leg's six angles (hip yaw first).
    ANKLE_PITCH, ANKLE_ROLL = 4, 5

    def __init__(self) -> None:
        self.gains: dict[str, float] | None = None
        self._height = self._gravity = math.nan
        self._pose_com: Callable[[float], np.ndarray] | None = None
        self._half: np.ndarray | None = None
        self.theta = np.zeros((2, 2))  # (right, left) x (pitch, roll) [rad]
        self.delta = np.zeros(2)
        self._wrench = np.zeros((2, 3))  # filtered (force [N], first moment x, y [N m]) per foot
        self._frames: list = [None, None]  # per foot: pads' centre, forward and left axes
        self._t_obs: float | None = None
        self._stance: bool | None = None
        self._e: np.ndarray | None = None
        self._de = np.zeros(2)
        self._hist: list[tuple[float, np.ndarray]] = []

    def bind(self, com_height: float, gravity: float) -> None:
        if not (com_height > 0.0 and gravity > 0.0):
            raise ParameterError("com_height, gravity", (com_height, gravity), "positive")
        self._height, self._gravity = float(com_height), float(gravity)

    def attach(self, robot: Any, pose_com: Callable[[float], np.ndarray]) -> None:
        if not math.isfinite(self._height):
            raise ParameterError("stabilizer", self.name, "bound to a model (bind) before attach")
        self.gains = scaled_gains(float(robot.total_mass), self._height, self._gravity)
        pads = np.abs(np.asarray(robot.sole.pad_offsets, dtype=float))
        self._half = pads.max(axis=0)  # the pads' rectangle half sizes (x, y) [m]
        self._pose_com = pose_com

    def leg_offsets(self) -> np.ndarray:
        out = np.zeros(12)
        for i in range(2):  # right leg (columns 0-5), left leg (6-11)
            out[6 * i + self.ANKLE_PITCH] = self.theta[i, 0]
            out[6 * i + self.ANKLE_ROLL] = self.theta[i, 1]
        return out

    def correct(self, t: float, com: np.ndarray, estimate: Any) -> np.ndarray:
        if self.gains is None or self._pose_com is None:
            raise ParameterError("stabilizer", self.name, "attached to a walk (attach) before use")
        xy = np.asarray(com[:2], dtype=float)
        if self._hist and t <= self._hist[-1][0] + 1e-12:  # a knot solved again (re-plan)
            return np.asarray(com, dtype=float)
        self._hist = [*self._hist[-2:], (float(t), xy.copy())]
        if len(self._hist) < 3 or estimate is None or estimate.pad_forces is None:
            return np.asarray(com, dtype=float)
        (t0, c0), (t1, c1), (t2, c2) = self._hist
        h = t2 - t1
        g = self.gains
        model = np.asarray(self._pose_com(t1), dtype=float)[:2]
        e = np.asarray(estimate.com[:2], dtype=float) - model
        f = np.asarray(estimate.pad_forces, dtype=float)
        stance = bool(f[: f.size // 2].sum() >= f[f.size // 2 :].sum())  # the estimator's rule
        if stance != self._stance:  # the kinematic estimate re-anchors: no difference across
            self._e = None
        self._stance = stance
        if self._e is not None:
            a = 1.0 - math.exp(-h / self.VELOCITY_FILTER_S)
            self._de = self._de + a * ((e - self._e) / h - self._de)
        self._e = e
        acc = 2.0 * ((c2 - c1) / h - (c1 - c0) / (t1 - t0)) / (t2 - t0)
        p_ref = c1 - acc / g["omega"] ** 2 + (model - c1)
        p = np.asarray(estimate.zmp, dtype=float)
        if not np.all(np.isfinite(p)):
            return np.asarray(com, dtype=float)
        self.delta = -g["k1"] * e - g["k2"] * self._de + g["k3"] * (p_ref - p)
        self._damp(h, p_ref + self.delta, estimate.pad_forces, estimate.pad_positions)
        return np.asarray(com, dtype=float)

    def observe(self, t: float, pad_forces: np.ndarray, pad_positions: np.ndarray) -> None:
        """Each foot's force and first moment about its pads' centre, in its frame, filtered
        (first order, ``WRENCH_FILTER_S``) at the physics rate."""
        if self._t_obs is None or t <= self._t_obs:
            self._t_obs = t
            self._filter_pads(pad_forces, pad_positions, 1.0)
        else:
            a = 1.0 - math.exp(-(t - self._t_obs) / self.WRENCH_FILTER_S)
            self._t_obs = t
            self._filter_pads(pad_forces, pad_positions, a)

    def _filter_pads(self, pad_forces, pad_positions, a: float) -> None:
        """Each foot's pads' centre, forward (rear pads -> front pads) and left axes, force and
        first moment about the centre, filtered by ``a``. At every physics step, so on Python
        floats where numpy would round alike (the means, sums and the filter: elementwise or
        summed in order, as numpy's reductions over a few rows do) and numpy's products where
        BLAS rounds differently (the norm's and the moments' dot products): equal to the
        numpy form bit for bit (``tests/sim/test_stabilizer_lipm.py``)."""
        f = np.asarray(pad_forces, dtype=float)
        n = f.size // 2
        if n != 4:  # the float sums below are numpy's for four pads a foot (HOAP-2's)
            self._filter_pads_reference(pad_forces, pad_positions, a)
            return
        xy = np.asarray(pad_positions, dtype=float)[:, :2].tolist()
        # pads: left foot first, then right; rows of theta and the wrenches: right, then left
        for i, lo in ((1, 0), (0, n)):
            ff, pts = f[lo : lo + n], xy[lo : lo + n]
            cx, cy = _mean(pts)
            (fx, fy), (rx, ry) = _mean(pts[:2]), _mean(pts[2:])
            ax = np.array([fx - rx, fy - ry])
            ax = ax / math.sqrt(ax.dot(ax))  # np.linalg.norm's sqrt(x . x)
            ux, uy = ax.tolist()
            ay = np.array([-uy, ux])
            rel = np.array([[x - cx, y - cy] for x, y in pts])
            total, m0, m1 = _sum(ff.tolist()), ff @ (rel @ ax), ff @ (rel @ ay)
            w = self._wrench[i].tolist()
            self._wrench[i] = [w[0] + a * (total - w[0]), w[1] + a * (m0 - w[1]),
                               w[2] + a * (m1 - w[2])]  # fmt: skip
            self._frames[i] = (np.array([cx, cy]), ax, ay)

    def _filter_pads_reference(self, pad_forces, pad_positions, a: float) -> None:
        """:meth:`_filter_pads` in numpy (its first form), the reference it is tested against."""
        f = np.asarray(pad_forces, dtype=float)
        pos = np.asarray(pad_positions, dtype=float)
        n = f.size // 2
        for i, (ff, pp) in ((1, (f[:n], pos[:n])), (0, (f[n:], pos[n:]))):
            centre = pp[:, :2].mean(axis=0)
            ax = pp[:2, :2].mean(axis=0) - pp[2:, :2].mean(axis=0)  # rear pads -> front pads
            ax = ax / np.linalg.norm(ax)
            ay = np.array([-ax[1], ax[0]])
            rel = pp[:, :2] - centre
            moment = np.array([ff @ (rel @ ax), ff @ (rel @ ay)])  # first moment [N m]
            self._wrench[i] = self._wrench[i] + a * (np.r_[ff.sum(), moment] - self._wrench[i])
            self._frames[i] = (centre, ax, ay)

    def _damp(self, h: float, p_d: np.ndarray, forces, positions) -> None:
        """One Euler step of both feet's damping control towards the desired ZMP ``p_d``: on
        floats (elementwise, as numpy's (2,) arrays round) but the centre of pressure's two dot
        products (BLAS's); equal to :meth:`_damp_reference` bit for bit (tested)."""
        if self._t_obs is None:  # driven without observe(): the knot's reading, unfiltered
            self._filter_pads(forces, positions, 1.0)
        d, tc = self.gains["damping"], self.gains["time_constant"]
        wrench = self._wrench.tolist()
        loaded = [wrench[i][0] > LOADED_N for i in (0, 1)]
        hx, hy = self._half.tolist()
        for i in (0, 1):
            t0, t1 = self.theta[i].tolist()
            r0, r1 = -t0 / tc, -t1 / tc  # relax
            if not loaded[i] or self._frames[i] is None:
                self.theta[i] = [t0 + h * r0, t1 + h * r1]
                continue
            centre, ax, ay = self._frames[i]
            force, m0, m1 = wrench[i]
            want = centre + self.delta if all(loaded) else p_d
            off = want - centre
            gx, gy = float(off @ ax), float(off @ ay)
            gx, gy = min(max(gx, -hx), hx), min(max(gy, -hy), hy)  # np.clip: the reachable CoPs
            e0, e1 = force * gx - m0, force * gy - m1  # tau_d - tau, as first moments
            self.theta[i] = [t0 + h * (e0 / d + r0), t1 + h * (-e1 / d + r1)]

    def _damp_reference(self, h: float, p_d: np.ndarray, forces, positions) -> None:
        """:meth:`_damp` in numpy (its first form), the reference it is tested against."""
        if self._t_obs is None:  # driven without observe(): the knot's reading, unfiltered
            self._filter_pads(forces, positions, 1.0)
        d, tc = self.gains["damping"], self.gains["time_constant"]
        loaded = [self._wrench[i, 0] > LOADED_N for i in (0, 1)]
        for i in (0, 1):
            relax = -self.theta[i] / tc
            if not loaded[i] or self._frames[i] is None:
                self.theta[i] = self.theta[i] + h * relax
                continue
            centre, ax, ay = self._frames[i]
            force, moment = self._wrench[i, 0], self._wrench[i, 1:]
            want = centre + self.delta if all(loaded) else p_d
            goal = np.array([(want - centre) @ ax, (want - centre) @ ay])
            goal = np.clip(goal, -self._half, self._half)  # the reachable centres of pressure
            err = force * goal - moment  # tau_d - tau, as first moments in the foot frame
            rate = np.array([err[0], -err[1]]) / d
            self.theta[i] = self.theta[i] + h * (rate + relax)


def _sum(values: list[float]) -> float:
    """The sum in order from the first value (numpy's sum of a few values, its mean's over
    rows)."""
    out = values[0]
    for v in values[1:]:
        out += v
    return out


def _mean(points: list[list[float]]) -> tuple[float, float]:
    """The mean of (x, y) points, as numpy's ``mean(axis=0)``: summed in order, divided."""
    n = len(points)
    return _sum([p[0] for p in points]) / n, _sum([p[1] for p in points]) / n
