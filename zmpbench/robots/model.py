"""A biped's description as data, and the link table built from it.

:class:`BipedDescription` holds the figures the URDF builder (:mod:`zmpbench.robots.urdf`) and
the leg kinematics (:mod:`zmpbench.robots.kinematics`) use: the hip spacing, thigh, shank and
ankle-to-sole lengths, the sole and its force-sensor pads, the leg joint limits, the leg links'
masses, CoMs and inertias, collision boxes, the pelvis and the upper body (as ready
:class:`LinkSpec` rows hung from the pelvis), the standing pose of the non-leg joints and the
actuator limits. :func:`build_links` turns it into the link table, in URDF (and PyBullet index)
order. HOAP-2 (:data:`zmpbench.robots.hoap2.params.HOAP2`) is its first instance; the long-leg
variant (:mod:`zmpbench.robots.long_leg`) is the second, built by the same code.

The leg structure is fixed: two 6-joint legs (hip yaw Z, hip roll X, hip pitch Y, knee Y, ankle
pitch Y, ankle roll X), the three hip axes meeting at the hip joint, the ankle axes meeting at
the ankle, a sole frame ``{R,L}LEGEE`` on the sole surface under the ankle, and point-like
sensor pads ``{R,L}LEG_FSR_<pad>`` under the sole. Link names follow V6 (``ROOT``, ``RLEG1`` ..
``RLEG6``), joint names ``rleg_hip_yaw`` ... ``lleg_ankle_roll``.

Conventions: metres, kilograms, kg m^2, radians unless a name ends in ``_deg``. Frame x
forward, y left, z up. Every link frame is parallel to its parent's at zero joint angles;
``origin`` is the joint position in the parent frame, ``com`` the centre of mass in the link
frame, ``inertia`` the tensor about the CoM in link axes (matrix entries, so ``ixy`` is the
(0, 1) entry of the tensor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

Axis = Literal["X", "Y", "Z"]
JointType = Literal["floating", "revolute", "fixed"]
Side = Literal["R", "L"]

AXIS_VECTORS: dict[str, tuple[float, float, float]] = {
    "X": (1.0, 0.0, 0.0),
    "Y": (0.0, 1.0, 0.0),
    "Z": (0.0, 0.0, 1.0),
}

LEG_JOINT_SUFFIXES = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
LEG_AXES: tuple[Axis, ...] = ("Z", "X", "Y", "Y", "Y", "X")
#: Leg joints whose range is mirrored on the left leg (Z or X axes, the same +Z/+X both sides).
MIRRORED_LEG_JOINTS = frozenset(
    s for s, a in zip(LEG_JOINT_SUFFIXES, LEG_AXES, strict=True) if a in ("X", "Z")
)


@dataclass(frozen=True)
class Inertia:
    """Inertia tensor about the CoM, in link axes (kg m^2); off-diagonals are matrix entries."""

    ixx: float
    ixy: float
    ixz: float
    iyy: float
    iyz: float
    izz: float

    def matrix(self) -> np.ndarray:
        """Return the symmetric 3x3 tensor (kg m^2)."""
        return np.array(
            [
                [self.ixx, self.ixy, self.ixz],
                [self.ixy, self.iyy, self.iyz],
                [self.ixz, self.iyz, self.izz],
            ]
        )


ZERO_INERTIA = Inertia(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Box:
    """Primitive box shape: full edge lengths ``size`` (m), centre ``centre`` in the link frame (m)."""

    size: tuple[float, float, float]
    centre: tuple[float, float, float]


@dataclass(frozen=True)
class Sphere:
    """Primitive sphere shape: ``radius`` (m), centre ``centre`` in the link frame (m)."""

    radius: float
    centre: tuple[float, float, float]


Shape = Box | Sphere


@dataclass(frozen=True)
class LinkSpec:
    """One link and the joint that connects it to its parent.

    Attributes:
        name: link name (V6 names where V6 has the link).
        parent: parent link name, ``None`` for the pelvis.
        joint: joint name (``None`` for the pelvis).
        joint_type: ``"floating"``, ``"revolute"`` or ``"fixed"``.
        axis: joint axis in the link frame (``None`` unless revolute).
        origin: joint position in the parent link's frame (m).
        mass: kg.
        com: centre of mass in the link frame (m).
        inertia: tensor about the CoM (kg m^2).
        limit_deg: joint range (deg), ``None`` unless revolute.
        collision: primitive collision boxes (m), also used as visuals.
        source: where the figures come from.
    """

    name: str
    parent: str | None
    joint: str | None
    joint_type: JointType
    axis: Axis | None
    origin: tuple[float, float, float]
    mass: float = 0.0
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: Inertia = ZERO_INERTIA
    limit_deg: tuple[float, float] | None = None
    collision: tuple[Shape, ...] = ()
    source: str = "V6"

    @property
    def limit_rad(self) -> tuple[float, float] | None:
        """Joint range in radians, or ``None``."""
        if self.limit_deg is None:
            return None
        return (math.radians(self.limit_deg[0]), math.radians(self.limit_deg[1]))


@dataclass(frozen=True)
class MassProps:
    """A link's mass [kg], CoM in the link frame [m] and inertia about the CoM [kg m^2]."""

    mass: float
    com: tuple[float, float, float]
    inertia: Inertia
    source: str = "V6"

    def stretched_z(self, s: float) -> MassProps:
        """This link stretched by ``s`` along its z axis (its length) with the same mass per
        length: mass ``s m``, CoM z ``s z``; the second moments ``C = tr(I)/2 - I`` (about the
        CoM) become ``s S C S`` with ``S = diag(1, 1, s)``, and ``I' = tr(C') - C'``. A physical
        tensor (triangle inequality) stays physical."""
        i = self.inertia.matrix()
        c = np.trace(i) / 2.0 * np.eye(3) - i
        sm = np.diag([1.0, 1.0, s])
        c2 = s * sm @ c @ sm
        i2 = np.trace(c2) * np.eye(3) - c2
        cx, cy, cz = self.com
        return MassProps(
            s * self.mass,
            (cx, cy, s * cz),
            Inertia(
                float(i2[0, 0]),
                float(i2[0, 1]),
                float(i2[0, 2]),
                float(i2[1, 1]),
                float(i2[1, 2]),
                float(i2[2, 2]),
            ),
            f"{self.source}, stretched x{s:g} along z",
        )


def mirror_range(r: tuple[float, float]) -> tuple[float, float]:
    """Mirror a joint range about zero: ``[lo, hi] -> [-hi, -lo]`` (for X/Z joints of the other side)."""
    return (-r[1], -r[0])


@dataclass(frozen=True)
class BipedDescription:
    """The figures of one biped (module docstring); hashable, so it can key caches.

    Attributes:
        name: the URDF's robot name.
        hip_y: the hip joints' distance from the pelvis origin across (half the hip spacing) [m].
        thigh: hip-pitch to knee axis [m].
        shank: knee to ankle-pitch axis [m].
        ankle_to_sole: the sole surface below the ankle axes [m].
        sole_size: sole length x width [m].
        sole_centre_ahead: the sole centre ahead of the ankle axis [m].
        sole_plate_thickness: the rigid sole plate above the pads [m].
        pad_radius: the sensor pads' sphere radius [m] (their lowest point is the sole surface).
        pad_offsets: the pads' (x, y) from the sole centre [m], in the order of ``pad_names``.
        pad_names: e.g. ``("FL", "FR", "RL", "RR")``.
        leg_limits_deg: the right leg's joint ranges [deg] in :data:`LEG_JOINT_SUFFIXES` order
            (the left leg's Z/X ranges are mirrored).
        right_leg, left_leg: the six leg links' :class:`MassProps`, hip yaw link first.
        hip_box, thigh_box, shank_box, foot_box: collision boxes of links 2, 3, 4 and 6 of a leg
            (the foot box also carries the sole plate, built from the sole figures).
        pelvis: the ``ROOT`` link (mass, CoM, inertia, collision).
        upper_body: every other link (torso, arms, head...) in URDF order, each hung from
            ``ROOT`` or from an earlier one.
        rest_angles_deg: the standing pose's non-leg joint angles [deg] (others zero).
        max_torque, max_velocity: actuator limits [N m], [rad/s].
    """

    name: str
    hip_y: float
    thigh: float
    shank: float
    ankle_to_sole: float
    sole_size: tuple[float, float]
    sole_centre_ahead: float
    sole_plate_thickness: float
    pad_radius: float
    pad_offsets: tuple[tuple[float, float], ...]
    pad_names: tuple[str, ...]
    leg_limits_deg: tuple[tuple[float, float], ...]
    right_leg: tuple[MassProps, ...]
    left_leg: tuple[MassProps, ...]
    hip_box: Box
    thigh_box: Box
    shank_box: Box
    foot_box: Box
    pelvis: LinkSpec
    upper_body: tuple[LinkSpec, ...]
    rest_angles_deg: tuple[tuple[str, float], ...]
    max_torque: float
    max_velocity: float

    def __post_init__(self) -> None:
        if len(self.leg_limits_deg) != 6 or len(self.right_leg) != 6 or len(self.left_leg) != 6:
            raise ValueError(f"{self.name}: a leg has six joints (limits and links)")
        if len(self.pad_offsets) != len(self.pad_names):
            raise ValueError(f"{self.name}: one pad offset per pad name")
        for x in (self.hip_y, self.thigh, self.shank, self.ankle_to_sole, *self.sole_size):
            if not (math.isfinite(x) and x > 0.0):
                raise ValueError(f"{self.name}: lengths must be positive, got {x!r}")

    @property
    def hip_spacing(self) -> float:
        """Lateral distance between the hip joints [m]."""
        return 2.0 * self.hip_y

    @property
    def reach(self) -> float:
        """Longest hip-ankle distance [m] (thigh + shank)."""
        return self.thigh + self.shank

    def leg_limits(self, side: Side) -> dict[str, tuple[float, float]]:
        """Joint ranges (deg) of one leg, keyed by joint suffix (``"hip_yaw"``...)."""
        r = dict(zip(LEG_JOINT_SUFFIXES, self.leg_limits_deg, strict=True))
        if side == "R":
            return r
        return {k: (mirror_range(v) if k in MIRRORED_LEG_JOINTS else v) for k, v in r.items()}

    def with_legs(self, name: str, thigh: float, shank: float) -> BipedDescription:
        """This robot with other thigh and shank lengths: links 3 and 4 of each leg (thigh,
        shank) stretched along their length (:meth:`MassProps.stretched_z`, same mass per
        length), their collision boxes too; everything else unchanged."""
        st, ss = thigh / self.thigh, shank / self.shank

        def legs(ms: tuple[MassProps, ...]) -> tuple[MassProps, ...]:
            return (ms[0], ms[1], ms[2].stretched_z(st), ms[3].stretched_z(ss), ms[4], ms[5])

        def box(b: Box, s: float) -> Box:
            return Box((b.size[0], b.size[1], s * b.size[2]), (*b.centre[:2], s * b.centre[2]))

        return replace(
            self,
            name=name,
            thigh=thigh,
            shank=shank,
            right_leg=legs(self.right_leg),
            left_leg=legs(self.left_leg),
            thigh_box=box(self.thigh_box, st),
            shank_box=box(self.shank_box, ss),
        )


def leg_joint_names(side: Side) -> tuple[str, ...]:
    """The six joint names of one leg, hip yaw first."""
    s = "r" if side == "R" else "l"
    return tuple(f"{s}leg_{k}" for k in LEG_JOINT_SUFFIXES)


def _leg_links(d: BipedDescription, side: Side) -> list[LinkSpec]:
    s = "r" if side == "R" else "l"
    y = -d.hip_y if side == "R" else d.hip_y
    lim = d.leg_limits(side)
    masses = d.right_leg if side == "R" else d.left_leg
    plate = Box(
        (d.sole_size[0], d.sole_size[1], d.sole_plate_thickness),
        (
            d.sole_centre_ahead,
            0.0,
            -d.ankle_to_sole + 2 * d.pad_radius + d.sole_plate_thickness / 2,
        ),
    )
    pad = Sphere(d.pad_radius, (0.0, 0.0, d.pad_radius))
    origins = [
        (0.0, y, 0.0),
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0),
        (0.0, 0.0, -d.thigh),
        (0.0, 0.0, -d.shank),
        (0.0, 0.0, 0.0),
    ]
    coll: list[tuple[Shape, ...]] = [
        (),
        (d.hip_box,),
        (d.thigh_box,),
        (d.shank_box,),
        (),
        (d.foot_box, plate),
    ]
    links = []
    parent = "ROOT"
    for i, (suffix, axis) in enumerate(zip(LEG_JOINT_SUFFIXES, LEG_AXES, strict=True)):
        name = f"{side}LEG{i + 1}"
        mp = masses[i]
        links.append(
            LinkSpec(
                name,
                parent,
                f"{s}leg_{suffix}",
                "revolute",
                axis,
                origins[i],
                mp.mass,
                mp.com,
                mp.inertia,
                lim[suffix],
                coll[i],
                mp.source,
            )
        )
        parent = name
    ee = f"{side}LEGEE"
    links.append(
        LinkSpec(ee, parent, f"{s}leg_sole_fixed", "fixed", None, (0.0, 0.0, -d.ankle_to_sole))
    )
    for sname, (dx, dy) in zip(d.pad_names, d.pad_offsets, strict=True):
        links.append(
            LinkSpec(
                f"{side}LEG_FSR_{sname}",
                ee,
                f"{s}leg_fsr_{sname.lower()}_fixed",
                "fixed",
                None,
                (d.sole_centre_ahead + dx, dy, 0.0),
                collision=(pad,),
                source="model choice",
            )
        )
    return links


def build_links(d: BipedDescription) -> tuple[LinkSpec, ...]:
    """All links in URDF (and PyBullet index) order: the pelvis, the right leg (six links, the
    sole frame, the pads), the left leg, then ``d.upper_body``."""
    return (d.pelvis, *_leg_links(d, "R"), *_leg_links(d, "L"), *d.upper_body)


def joint_names(links: tuple[LinkSpec, ...]) -> tuple[str, ...]:
    """The revolute joints of a link table, in its order."""
    return tuple(lk.joint for lk in links if lk.joint_type == "revolute" and lk.joint)
