"""Force-sensor emulation and ZMP for the HOAP-2 model.

Each sole carries four sensor pads (spheres of radius 2 mm, links ``RLEG_FSR_FL`` ... ``LLEG_FSR_RR``,
fixed under the sole frame at +-0.040 m in x and +-0.025 m in y from the sole centre, which is
0.009 m ahead of the ankle; a pad's link frame is its lowest point when the foot is flat). The
robot stands on the pads only, so a pad's normal force is the sum of the normal forces of
PyBullet's contact points on that pad's link, and the sensor ZMP is

    p_zmp = sum_i f_i p_i / sum_i f_i

over the pads in contact, with ``p_i`` the pad's centre projected on the ground (world xy of the
sphere centre: exactly where a sphere touches flat ground, whatever the foot's tilt). Forces are in newtons, positions in metres, world frame; the ZMP is returned as
xy on the ground plane. The pads' order is :data:`~zmpbench.robots.hoap2.params.SENSOR_NAMES`
(front-left, front-right, rear-left, rear-right).

The functions read PyBullet's contact points from the *last* ``stepSimulation``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from zmpbench.robots.hoap2.params import PAD_RADIUS_M, SENSOR_NAMES

if TYPE_CHECKING:
    from zmpbench.robots.hoap2.world import HoapWorld

FEET = ("R", "L")
#: A pad counts as in contact above this normal force (N).
CONTACT_THRESHOLD_N = 1e-3


def pad_link_names(foot: str) -> tuple[str, ...]:
    """Link names of the four pads of ``foot`` (``"R"`` or ``"L"``) in sensor order."""
    return tuple(f"{foot}LEG_FSR_{s}" for s in SENSOR_NAMES)


def foot_forces(world: HoapWorld) -> dict[str, np.ndarray]:
    """Normal force (N) on each of the four pads of each foot: ``{"R": array(4), "L": array(4)}``."""
    c = world.client
    out: dict[str, np.ndarray] = {}
    for foot in FEET:
        f = np.zeros(len(SENSOR_NAMES))
        for k, name in enumerate(pad_link_names(foot)):
            link = world.link_index[name]
            f[k] = sum(
                pt[9]
                for ground in world.ground_bodies
                for pt in c.getContactPoints(bodyA=world.robot, bodyB=ground, linkIndexA=link)
            )
        out[foot] = f
    return out


def pad_positions(world: HoapWorld) -> dict[str, np.ndarray]:
    """World positions (m, shape (4, 3)) of the pads' sphere centres, per foot (xy = contact point)."""
    centre = np.array([0.0, 0.0, PAD_RADIUS_M, 1.0])
    return {
        foot: np.array([(world.link_pose(n) @ centre)[:3] for n in pad_link_names(foot)])
        for foot in FEET
    }


def zmp_from_forces(
    forces: np.ndarray, positions: np.ndarray, threshold: float = CONTACT_THRESHOLD_N
) -> np.ndarray:
    """Centre of pressure (xy, m) of point normal forces; NaN (2,) if no force exceeds ``threshold``.

    Args:
        forces: normal forces (N), shape (n,).
        positions: application points (m), shape (n, 2) or (n, 3).
        threshold: forces at or below it are ignored (N).
    """
    f = np.asarray(forces, dtype=float)
    p = np.asarray(positions, dtype=float)[:, :2]
    m = f > threshold
    if not np.any(m):
        return np.full(2, np.nan)
    return (f[m, None] * p[m]).sum(axis=0) / f[m].sum()


@dataclass(frozen=True)
class ZmpReading:
    """Sensor ZMP of one instant. Positions are world xy (m); NaN where there is no contact.

    Attributes:
        right, left: each foot's ZMP from its own four pads.
        both: ZMP from all eight pads.
        forces: per-foot pad forces (N), as :func:`foot_forces`.
        contact: per-foot flag, True if any pad of that foot is in contact.
    """

    right: np.ndarray
    left: np.ndarray
    both: np.ndarray
    forces: dict[str, np.ndarray]
    contact: dict[str, bool]

    @property
    def total_force(self) -> float:
        """Sum of the eight pads' normal forces (N)."""
        return float(sum(f.sum() for f in self.forces.values()))


def sensor_zmp(world: HoapWorld, threshold: float = CONTACT_THRESHOLD_N) -> ZmpReading:
    """ZMP from the eight emulated force sensors (see the module docstring)."""
    forces = foot_forces(world)
    pos = pad_positions(world)
    zr = zmp_from_forces(forces["R"], pos["R"], threshold)
    zl = zmp_from_forces(forces["L"], pos["L"], threshold)
    zb = zmp_from_forces(
        np.concatenate([forces["R"], forces["L"]]), np.vstack([pos["R"], pos["L"]]), threshold
    )
    contact = {foot: bool(np.any(forces[foot] > threshold)) for foot in FEET}
    return ZmpReading(zr, zl, zb, forces, contact)


def _ground_contacts(world: HoapWorld) -> list:
    """Every contact point between the robot and the ground bodies (plane or terrain blocks)."""
    c = world.client
    return [
        pt for g in world.ground_bodies for pt in c.getContactPoints(bodyA=world.robot, bodyB=g)
    ]


def contact_zmp(world: HoapWorld) -> np.ndarray:
    """Reference ZMP (xy, m): centre of pressure of *all* robot-ground contact points PyBullet reports.

    On flat ground the friction forces lie in the plane, so the CoP of the normal forces at their
    points on the ground is the ZMP. NaN (2,) if there is no contact.
    """
    pts = _ground_contacts(world)
    if not pts:
        return np.full(2, np.nan)
    f = np.array([pt[9] for pt in pts])
    p = np.array([pt[6] for pt in pts])
    return zmp_from_forces(f, p, threshold=0.0)


def non_foot_contacts(world: HoapWorld) -> list[str]:
    """Names of robot links other than the sensor pads that touch the ground (e.g. after a fall)."""
    pads = {world.link_index[n] for foot in FEET for n in pad_link_names(foot)}
    names = {v: k for k, v in world.link_index.items()}
    pts = _ground_contacts(world)
    return sorted({names[pt[3]] for pt in pts if pt[3] not in pads})
