"""The physical limit beside each measured impulse (``docs/robustness.md``).

An impulse ``J`` on a robot of mass ``m`` changes its whole-body linear momentum by ``J``
wherever it acts (Newton), so the CoM velocity by ``J / m``; for a LIPM with
``omega = sqrt(g / H)`` the capture point ``xi = c + cdot / omega`` moves by ``J / (m omega)``.
An ankle strategy (no step, no angular momentum) recovers while ``xi`` stays over the support:
``J <= m omega d``, ``d`` the distance from ``xi`` to the support's edge along the push
(:func:`impulse_bound`). The push acts at the pelvis, not at the CoM: the same momentum, plus an
angular momentum ``(p_pelvis - c) x J`` that the bound ignores (the pelvis is ~2 cm above this
robot's CoM). Standing, ``xi`` is the ZMP at the feet's midpoint and the support the eight
pads' hull (:func:`zmpbench.sim.disturbances.standing_push_bound`); walking,
:func:`walking_bound` takes the planned CoM's capture point and the reference's support polygon
at the onset.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from zmpbench.checks import as_float
from zmpbench.errors import ParameterError
from zmpbench.sim.disturbances import GRAVITY


def impulse_bound(
    mass: float, com_height: float, distance: float, gravity: float = GRAVITY
) -> float:
    """``m omega d`` [N s] with ``omega = sqrt(g / H)`` (module docstring); a distance <= 0
    (the capture point already on or past the edge) gives 0."""
    m = as_float("mass", mass, ParameterError)
    h = as_float("com_height", com_height, ParameterError)
    d = as_float("distance", distance, ParameterError)
    g = as_float("gravity", gravity, ParameterError)
    if m <= 0.0:
        raise ParameterError("mass", mass, "> 0 kg")
    if h <= 0.0:
        raise ParameterError("com_height", com_height, "> 0 m")
    if g <= 0.0:
        raise ParameterError("gravity", gravity, "> 0 m/s^2")
    return m * math.sqrt(g / h) * max(d, 0.0)


def finite_push_factor(omega: float, duration: float) -> float:
    """How much a push of constant force over ``duration`` [s] may exceed the impulsive bound
    when the ZMP sits on the edge throughout: the capture point obeys ``xi' = omega (xi - p) +
    F / (m omega)``, so from rest with ``p`` at the edge (distance ``d``) ``xi(T) <= p`` gives
    ``J <= m omega d * wT e^wT / (e^wT - 1)`` (``w T`` = ``omega * duration``; 1 as T -> 0,
    1.36 for HOAP-2's 0.1 s pushes). An upper bound of the ankle strategy for such a push."""
    x = as_float("omega * duration", omega * duration, ParameterError)
    if x <= 0.0:
        raise ParameterError("duration", duration, "> 0 s")
    return x * math.exp(x) / math.expm1(x)


def distance_to_edge(polygon: np.ndarray, point: np.ndarray, direction_deg: float) -> float:
    """How far ``point`` (2,) can move along ``direction_deg`` before it leaves the convex,
    counter-clockwise ``polygon`` (m, 2) [m]; negative (minus its distance to the nearest edge
    line) when it is outside already."""
    from zmpbench.reference import polygon_halfspaces

    a, b = polygon_halfspaces(np.asarray(polygon, dtype=float))
    p = np.asarray(point, dtype=float)
    slack = b - a @ p
    if np.any(slack < 0.0):
        return float(np.min(slack))
    u = np.array([math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg))])
    along = a @ u
    ahead = along > 1e-12
    return float(np.min(slack[ahead] / along[ahead]))


def walking_bound(ctrl: Any, t: float, direction_deg: float) -> tuple[float, float]:
    """The ankle-strategy bound [N s] of a push at time ``t`` [s] on the walk ``ctrl`` (a
    :class:`~zmpbench.sim.controller.WalkingController`), and the capture point's distance to
    the edge [m]: the planned CoM's capture point at the generator sample of ``t`` and that
    sample's support polygon (both world frame)."""
    traj, ref = ctrl.trajectory, ctrl.reference
    k = min(max(int(round(t / ctrl.generator_dt)), 0), len(ref) - 1)
    omega = math.sqrt(ctrl.model.gravity / ctrl.com_height)
    xi = np.asarray(traj.com[k], dtype=float)[:2] + np.asarray(traj.com_velocity[k])[:2] / omega
    d = distance_to_edge(ref.polygon(k), xi, direction_deg)
    mass = float(ctrl.robot.total_mass)
    return impulse_bound(mass, ctrl.com_height, d, ctrl.model.gravity), d
