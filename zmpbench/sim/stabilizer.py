"""The stabilizer hook of the control loop: the CoM command passes through it before the IK.

A stabilizer maps the generator's CoM command at a control tick and the estimated state
(:class:`~zmpbench.sim.estimation.StateEstimate`) to the CoM command the IK solves for. The
default, ``"identity"``, returns the command unchanged, so an open-loop walk reads its precomputed
joint targets (the paper's scheme); any other stabilizer makes the loop solve the IK online.
Stabilizers register by name (:func:`register_stabilizer`), as generators do. A stabilizer's
correction is evaluated when the loop solves an IK knot (every ``timing.ik_dt``), from the
estimate made at that physics step; :meth:`Stabilizer.bind` gives it the walk's model first.

Published laws here and in plug-in modules:

* ``"com_zmp"`` (:class:`ComZmpStabilizer`): the CoM-ZMP controller of Choi, Kim, Oh and You,
  "On the walking control for humanoid robot based on kinematic resolution of CoM Jacobian with
  embedded motion", ICRA 2006 (doi:10.1109/ROBOT.2006.1642102), as bipedal-locomotion-framework's
  ``CoMZMPController`` states it: ``x_dot = x_dot* - K_zmp (p* - p) + K_com (x* - x)``. Gains from
  the walk's LIPM, ``omega = sqrt(g / H)``: ``K_zmp = omega / 2``, ``K_com = 2 omega`` (Choi's
  conditions ``K_com > omega > K_zmp > 0``), the same on every terrain (``docs/simulation.md``).
* ``"lipm_tracking"`` (:class:`~zmpbench.sim.stabilizer_lipm.LipmTrackingStabilizer`): Kajita et
  al. 2010's ZMP feedback with foot damping control, as in hrpsys-base's Stabilizer; it leaves
  the CoM command alone and turns the ankles (:meth:`Stabilizer.leg_offsets`).
* ``"edge_damping"`` (:class:`~zmpbench.sim.stabilizer_edge.EdgeDampingStabilizer`): the same
  foot damping with no ZMP feedback, acting only while a foot's centre of pressure is near an
  edge of its sole (a foot resting on one edge turns onto its other pads).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any

import numpy as np

from zmpbench.errors import ParameterError, UnknownNameError


class UnknownStabilizerError(UnknownNameError):
    """No stabilizer is registered under the requested name."""

    kind = "stabilizer"


class Stabilizer(ABC):
    """Maps (time, CoM command (3,), estimate) to the CoM command (3,) the IK solves for."""

    name: str = ""
    #: Whether the stabilizer changes nothing (the loop then skips the online IK).
    is_identity: bool = False
    #: Whether it reads the estimate (the loop then runs the estimator at every control tick).
    needs_estimate: bool = True
    #: Whether :meth:`observe` reads the force sensors after every physics step.
    observes_pads: bool = False

    @abstractmethod
    def correct(self, t: float, com: np.ndarray, estimate: Any) -> np.ndarray:
        """The corrected CoM command [m] at time ``t`` [s]."""

    def bind(self, com_height: float, gravity: float) -> None:
        """The walk's LIPM, before the first :meth:`correct` (default: unused)."""
        return None

    def attach(self, robot: Any, pose_com: Callable[[float], np.ndarray]) -> None:
        """The walk's robot and the model CoM (3,) of the pose commanded at a time (the
        loop's :meth:`~zmpbench.sim.loop.OnlineTargets.pose_com`), before the first
        :meth:`correct` of an online walk (default: unused)."""
        return None

    def observe(self, t: float, pad_forces: np.ndarray, pad_positions: np.ndarray) -> None:
        """The force sensors' readings (2 n,) [N] and the pads' positions (2 n, 3) [m] after
        every physics step of an online walk, for a stabilizer that filters them at the physics
        rate (called only when :attr:`observes_pads`; default: unused)."""
        return None

    def leg_offsets(self) -> np.ndarray | None:
        """Angles (12,) [rad] added to the IK's leg angles (right leg then left, each hip yaw
        first) at the knot just corrected, e.g. ankle rotations; None: none (the default)."""
        return None


class IdentityStabilizer(Stabilizer):
    """Changes nothing (the default)."""

    name = "identity"
    is_identity = True
    needs_estimate = False

    def correct(self, t: float, com: np.ndarray, estimate: Any) -> np.ndarray:
        return com


class ComZmpStabilizer(Stabilizer):
    """Choi et al. 2006's CoM-ZMP controller (module docstring), on the CoM command.

    At each IK knot ``t`` (step ``h`` since the last), with the generator's command ``x*`` (its
    horizontal part), the desired ZMP ``p* = x* - x*''/omega^2`` (the command's LIPM ZMP, its
    acceleration by the backward second difference of the last three knots' commands) and the
    sensor ZMP ``p`` of the estimate, the correction ``d = x_c - x*`` of the command ``x_c``
    obeys (explicit Euler over ``h``)::

        d_dot = -K_com d - K_zmp F(p* - p)

    ``p*`` is taken at the previous knot (the central second difference there), which is when the
    estimate was made (the loop solves knot ``t`` one IK period ahead). ``F`` is a first-order
    low-pass filter of time constant ``tau = FILTER_OMEGAS / omega`` on the ZMP error: the sensor
    ZMP holds the robot's acceleration (``p = x - x''/omega^2``), and fed back unfiltered through a
    5 ms knot loop with the servos' lag it made the paper walk chatter (pad forces 75-250 N for a
    70 N robot, no sensor loaded 43 % of the time, with K_zmp = omega/2).

    which is Choi's law ``x_c_dot = x_dot* - K_zmp (p* - p) + K_com (x* - x_c)`` with its CoM term
    on the commanded CoM: the estimated CoM carries the up-to-15 mm bias of the paper's fixed
    CoM-pelvis offset (``docs/simulation.md``), which the open-loop walk keeps, and this law is not
    to remove it. With the robot following its command and ``p`` its LIPM ZMP, the correction
    obeys ``(K_zmp/omega^2) d'' + d' + (K_com - K_zmp) d = 0``: stable for ``K_zmp > 0`` and
    ``K_com > K_zmp``; with ``K_zmp = omega/2``, ``K_com = 2 omega`` its poles are
    ``-omega (1 +- i sqrt(2))`` (damping 0.58). The height is not changed. Without a loaded
    sensor (NaN ZMP) the correction is held.
    """

    name = "com_zmp"
    #: Gains as multiples of omega: K_zmp = ZMP_GAIN omega, K_com = COM_GAIN omega; the sensor
    #: ZMP's first-order filter time constant FILTER_OMEGAS / omega [s].
    ZMP_GAIN = 0.1
    COM_GAIN = 2.0
    FILTER_OMEGAS = 1.0

    def __init__(self) -> None:
        self.omega: float | None = None
        self.k_zmp = self.k_com = math.nan
        self.d = np.zeros(2)
        self.tau = math.nan
        self._e = np.zeros(2)
        self._hist: list[tuple[float, np.ndarray]] = []

    def bind(self, com_height: float, gravity: float) -> None:
        if not (com_height > 0.0 and gravity > 0.0):
            raise ParameterError("com_height, gravity", (com_height, gravity), "positive")
        self.omega = math.sqrt(gravity / com_height)
        self.k_zmp = self.ZMP_GAIN * self.omega
        self.k_com = self.COM_GAIN * self.omega
        self.tau = self.FILTER_OMEGAS / self.omega

    def correct(self, t: float, com: np.ndarray, estimate: Any) -> np.ndarray:
        if self.omega is None:
            raise ParameterError("stabilizer", self.name, "bound to a model (bind) before use")
        xy = np.asarray(com[:2], dtype=float)
        if self._hist and t <= self._hist[-1][0] + 1e-12:  # a knot solved again (re-plan)
            return np.array([xy[0] + self.d[0], xy[1] + self.d[1], com[2]])
        self._hist = [*self._hist[-2:], (float(t), xy.copy())]
        p = None if estimate is None else np.asarray(estimate.zmp, dtype=float)
        if len(self._hist) == 3 and p is not None and np.all(np.isfinite(p)):
            (t0, c0), (t1, c1), (t2, c2) = self._hist
            h = t2 - t1
            acc = 2.0 * ((c2 - c1) / h - (c1 - c0) / (t1 - t0)) / (t2 - t0)
            error = c1 - acc / self.omega**2 - p  # p* at the previous knot, the estimate's time
            self._e = self._e + (1.0 - math.exp(-h / self.tau)) * (error - self._e)
            self.d = self.d + h * (-self.k_com * self.d - self.k_zmp * self._e)
        return np.array([xy[0] + self.d[0], xy[1] + self.d[1], com[2]])


_STABILIZERS: dict[str, type[Stabilizer]] = {
    "identity": IdentityStabilizer,
    "com_zmp": ComZmpStabilizer,
}


def register_stabilizer(cls: type[Stabilizer]) -> type[Stabilizer]:
    """Register a :class:`Stabilizer` subclass under ``cls.name`` (a class decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, Stabilizer)) or not cls.name:
        raise TypeError(f"{cls!r} is not a named Stabilizer subclass")
    _STABILIZERS[cls.name] = cls
    return cls


def list_stabilizers() -> list[str]:
    """Names of the registered stabilizers."""
    return sorted(_STABILIZERS)


def get_stabilizer(name: str) -> Stabilizer:
    """A stabilizer by name; :class:`UnknownStabilizerError` lists the known ones."""
    try:
        return _STABILIZERS[name]()
    except KeyError:
        raise UnknownStabilizerError(name, list_stabilizers()) from None


# the plug-in laws shipped with the package register themselves on import
from zmpbench.sim import stabilizer_edge as _stabilizer_edge  # noqa: E402, F401
from zmpbench.sim import stabilizer_lipm as _stabilizer_lipm  # noqa: E402, F401
