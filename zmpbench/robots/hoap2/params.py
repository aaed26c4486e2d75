"""HOAP-2 (Fujitsu) figures as Python data: the single source of the shipped URDF and the kinematics.

Sources (transcribed by hand from the project's ``robots/hoap2/parameters.yaml``; that file is not
read at run time):

* V6 = Choreonoid/OpenHRP body description ``hoap2prim.body`` (repository hinataros/V6): link tree,
  joint positions, masses, CoMs, full inertia tensors and the leg joint limits.
* Webots = the Webots HOAP-2 model (cyberbotics/webots, ``projects/robots/fujitsu/hoap2``):
  upper-body joint limits, the chest, the pelvis inertia, the hands, the actuator limits.

Choices (see ``docs/hoap2_model.md`` for the reasons):

* Chest (``TORSO``): the Webots chest, 2.37622 kg, instead of V6's 1.59374 kg (V6's TORSO figures are
  kept as :data:`V6_TORSO` for reference). With it and the Webots hands the robot weighs
  :data:`TOTAL_MASS_KG` = 7.12004 kg (maker: about 7 kg; Webots sums to 7.158 kg; V6 to 6.243 kg).
* Pelvis (``ROOT``) inertia: the Webots pelvis tensor; V6's ROOT tensor is a lumped
  pelvis+torso+head figure, wrong for the 0.498 kg pelvis alone. Mass and CoM stay V6's.
* Hands (``RHAND``/``LHAND``, not in V6): one X joint 0.1 m beyond the elbow, 0.0472 kg (Webots).
  Their CoM (0.02 m beyond the joint) and inertia (solid box 0.04 x 0.02 x 0.03 m) are assumptions.
* Leg limits: V6 lists the right leg's ranges for both legs; the left leg's yaw (Z) and roll (X) ranges
  are mirrored (``[lo, hi] -> [-hi, -lo]``) because both legs use the same +Z/+X axes. Webots does the
  same (its left hip yaw/roll ranges are the mirror of the right ones). Upper body: Webots ranges
  (given for the left side); the right arm's Z/X ranges are mirrored.
* Waist: the model's ``waist_pitch`` turns the chest about +Y of the pelvis (positive = bend forward),
  range [-1, 90] deg. Webots states the same joint as a rotation of the pelvis about (0, -1, 0) of the
  chest (its root is the chest), which is the same motion with the same sign.
* V6 rotorInertia values are left out (implausible as armature).

The figures are gathered in :data:`HOAP2`, a :class:`~zmpbench.robots.model.BipedDescription`
(the URDF builder and the kinematics read only that); the module constants stay for their users.

Conventions: metres, kilograms, kg m^2, radians in the data below unless a name ends in ``_deg``.
Frame x forward, y left, z up. ``ROOT`` is the pelvis, its origin midway between the hip joints. Every
link frame is parallel to its parent's at zero joint angles; ``origin`` is the joint position in the
parent frame, ``com`` the centre of mass in the link frame, ``inertia`` the tensor about the CoM in
link axes (matrix entries, so ``ixy`` is the (0, 1) entry of the tensor).
"""

from __future__ import annotations

import math
from typing import Literal

from zmpbench.robots.hoap2.mass_tables import (
    ARM_MASS_PROPS,
    LEG_MASS_PROPS,
    V6_ROOT_INERTIA,
    V6_TORSO,
)
from zmpbench.robots.model import (
    AXIS_VECTORS,
    LEG_AXES,
    LEG_JOINT_SUFFIXES,
    ZERO_INERTIA,
    Axis,
    BipedDescription,
    Box,
    Inertia,
    JointType,
    LinkSpec,
    MassProps,
    Shape,
    Sphere,
    build_links,
    joint_names,
    mirror_range,
)

__all__ = [  # the model's data classes live in zmpbench.robots.model; re-exported here
    "AXIS_VECTORS",
    "HOAP2",
    "JOINT_NAMES",
    "LEG_AXES",
    "LEG_JOINT_SUFFIXES",
    "LINKS",
    "LINKS_BY_NAME",
    "TOTAL_MASS_KG",
    "V6_ROOT_INERTIA",
    "V6_TORSO",
    "ZERO_INERTIA",
    "Axis",
    "Box",
    "Inertia",
    "JointType",
    "LinkSpec",
    "Shape",
    "Sphere",
    "arm_limits_deg",
    "leg_joint_names",
    "leg_limits_deg",
    "mirror_range",
    "stand_pose",
    "walk_pose",
]


# --- sole, sensors, actuators ------------------------------------------------------------------
ANKLE_TO_SOLE_M = 0.037  # V6: sole surface (ground contact plane) below the ankle axes
SOLE_SIZE_M = (0.098, 0.063)  # V6: length x width
SOLE_CENTRE_AHEAD_M = 0.009  # V6: sole centre ahead of the ankle axis
SOLE_PLATE_THICKNESS_M = 0.008  # model choice: the rigid sole plate, above the sensor pads
# Sensor pads are small spheres (model choice): PyBullet puts a single contact point under a sphere's
# centre, whereas a box pad on a plane got one point at a corner, 5 mm off the pad centre.
PAD_RADIUS_M = 0.002
# Sensor pad centres relative to the sole centre (model choice; the real positions are unpublished):
# order front-left, front-right, rear-left, rear-right.
SENSOR_OFFSETS_M: tuple[tuple[float, float], ...] = (
    (0.040, 0.025),
    (0.040, -0.025),
    (-0.040, 0.025),
    (-0.040, -0.025),
)
SENSOR_NAMES = ("FL", "FR", "RL", "RR")

# Webots' sole (Hoap2.proto, the "left touch"/"right touch" TouchSensor solids): boundingObject Box
# 0.015 x 0.062 x 0.094 turned 90 deg about y, i.e. 0.094 long, 0.062 wide, 0.015 thick, its centre
# at (0.0112, 0, -0.033) from the ankle axes (bottom face 0.0405 m below them; 0.02 kg).
WEBOTS_SOLE_BOX_M = (0.094, 0.062, 0.015)
WEBOTS_SOLE_CENTRE_AHEAD_M = 0.0112
WEBOTS_ANKLE_TO_SOLE_M = 0.0405
MAX_TORQUE_NM = 9.0  # Webots actuator figure (generic, not a datasheet)
MAX_VELOCITY_RAD_S = 5.0  # Webots actuator figure
WEBOTS_POSITION_P = 10.0  # Webots' default motor P gain (1/s): commanded velocity = P * error

# --- lengths used by the kinematics ------------------------------------------------------------
HIP_Y_M = 0.039  # hip joint y offset from ROOT (V6)
THIGH_M = 0.1  # V6
SHANK_M = 0.1  # V6

# Walking crouch of the Webots HOAP-2 example (deg) and the recorded walk's start pose.
WALK_POSE_WEBOTS_DEG = {
    "hip_pitch": -20.0,
    "knee": 40.0,
    "ankle_pitch": -22.0,
    "shoulder_pitch": 90.0,
    "shoulder_roll": 10.0,
    "elbow": -25.0,
}

# --- leg limits (deg): V6, right leg; left yaw/roll mirrored ----------------------------------------
_R_LEG_LIMITS = {
    "hip_yaw": (-90.0, 30.0),
    "hip_roll": (-30.0, 15.0),
    "hip_pitch": (-81.0, 70.0),
    "knee": (0.0, 129.0),
    "ankle_pitch": (-60.0, 60.0),
    "ankle_roll": (-24.0, 24.0),
}

# --- upper-body limits (deg): Webots, left side; right arm Z/X mirrored ----------------------------
_L_ARM_LIMITS = {
    "shoulder_pitch": (-91.0, 151.0),  # Y; arms forward at 0, down at +90
    "shoulder_roll": (-1.0, 96.0),  # Z
    "upper_arm_yaw": (-91.0, 91.0),  # X
    "elbow": (-115.0, 1.0),  # Y
    "hand": (-60.0, 60.0),  # X
}
ARM_JOINT_SUFFIXES = ("shoulder_pitch", "shoulder_roll", "upper_arm_yaw", "elbow", "hand")
_MIRRORED_ARM = {"shoulder_roll", "upper_arm_yaw", "hand"}
WAIST_LIMIT_DEG = (-1.0, 90.0)
NECK_PAN_LIMIT_DEG = (-60.0, 60.0)
NECK_TILT_LIMIT_DEG = (-15.0, 60.0)


def leg_limits_deg(side: Literal["R", "L"]) -> dict[str, tuple[float, float]]:
    """Joint ranges (deg) of one leg, keyed by joint suffix (``"hip_yaw"``...)."""
    return HOAP2.leg_limits(side)


def arm_limits_deg(side: Literal["R", "L"]) -> dict[str, tuple[float, float]]:
    """Joint ranges (deg) of one arm, keyed by joint suffix."""
    if side == "L":
        return dict(_L_ARM_LIMITS)
    return {k: (mirror_range(v) if k in _MIRRORED_ARM else v) for k, v in _L_ARM_LIMITS.items()}


# --- link table ----------------------------------------------------------------------------------
def _box_inertia(m: float, size: tuple[float, float, float]) -> Inertia:
    a, b, c = size
    return Inertia(
        m * (b * b + c * c) / 12, 0.0, 0.0, m * (a * a + c * c) / 12, 0.0, m * (a * a + b * b) / 12
    )


HAND_MASS_KG = 0.0472  # Webots
HAND_COM_M = (0.02, 0.0, 0.0)  # assumption
HAND_BOX_M = (0.04, 0.02, 0.03)  # assumption (inertia and collision)
HAND_JOINT_BEYOND_ELBOW_M = 0.1  # Webots

# Collision primitives (model choice; the pelvis/hip boxes follow the Webots boxes' sizes).
_THIGH_BOX = Box((0.05, 0.055, 0.06), (0.008, 0.0, -0.05))
_SHANK_BOX = Box((0.05, 0.055, 0.06), (0.008, 0.0, -0.05))
_HIP_BOX = Box((0.043, 0.054, 0.03), (0.0, 0.0, 0.0))
_FOOT_BOX = Box((0.07, 0.05, 0.016), (SOLE_CENTRE_AHEAD_M, 0.0, -0.019))


def _arm_links(side: Literal["R", "L"]) -> list[LinkSpec]:
    s = "r" if side == "R" else "l"
    y = -0.0995 if side == "R" else 0.0995
    lim = arm_limits_deg(side)
    axes: tuple[Axis, ...] = ("Y", "Z", "X", "Y")
    origins = [(-0.034, y, 0.09), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.101, 0.0, 0.0)]
    coll: list[tuple[Shape, ...]] = [
        (Box((0.04, 0.03, 0.04), (0.0, 0.011 if side == "L" else -0.011, -0.02)),),
        (),
        (Box((0.07, 0.04, 0.04), (0.05, 0.0, 0.0)),),
        (Box((0.07, 0.035, 0.035), (0.045, 0.0, 0.0)),),
    ]
    links = []
    parent = "TORSO"
    for i in range(4):
        name = f"{side}ARM{i + 1}"
        m, c, inertia = ARM_MASS_PROPS[name]
        suffix = ARM_JOINT_SUFFIXES[i]
        links.append(
            LinkSpec(
                name,
                parent,
                f"{s}arm_{suffix}",
                "revolute",
                axes[i],
                origins[i],
                m,
                c,
                inertia,
                lim[suffix],
                coll[i],
            )
        )
        parent = name
    links.append(
        LinkSpec(
            f"{side}HAND",
            parent,
            f"{s}arm_hand",
            "revolute",
            "X",
            (HAND_JOINT_BEYOND_ELBOW_M, 0.0, 0.0),
            HAND_MASS_KG,
            HAND_COM_M,
            _box_inertia(HAND_MASS_KG, HAND_BOX_M),
            lim["hand"],
            (Box(HAND_BOX_M, HAND_COM_M),),
            source="Webots (mass, joint); CoM and inertia assumed",
        )
    )
    links.append(
        LinkSpec(f"{side}ARMEE", parent, f"{s}arm_ee_fixed", "fixed", None, (0.10975, 0.0, 0.0))
    )
    return links


def _pelvis_and_upper_body() -> tuple[LinkSpec, tuple[LinkSpec, ...]]:
    root = LinkSpec(
        "ROOT",
        None,
        None,
        "floating",
        None,
        (0.0, 0.0, 0.0),
        0.49768,
        (0.008263, 0.000362639, 0.06056017),
        Inertia(1.6e-5, 5e-6, 7.1e-5, 3.45e-4, -1e-6, 3.30e-4),
        None,
        (
            Box((0.037, 0.1335, 0.0465), (0.0, 0.0, 0.055)),
            Box((0.035, 0.025, 0.08), (0.0, 0.039, 0.0315)),
            Box((0.035, 0.025, 0.08), (0.0, -0.039, 0.0315)),
        ),
        source="V6 mass and CoM; Webots pelvis inertia",
    )
    torso = LinkSpec(
        "TORSO",
        "ROOT",
        "waist_pitch",
        "revolute",
        "Y",
        (0.034, 0.0, 0.055),
        2.37622,
        (-0.030, 0.00028, 0.0672),
        Inertia(0.008602, -1.6e-5, 4.78e-4, 0.011272, -3e-6, 0.009781),
        WAIST_LIMIT_DEG,
        (Box((0.08, 0.13, 0.12), (-0.034, 0.0, 0.09)),),
        source="V6 joint position; Webots chest (mass, CoM, inertia) and range",
    )
    head1 = LinkSpec(
        "HEAD1",
        "TORSO",
        "neck_pan",
        "revolute",
        "Z",
        (-0.034, 0.0, 0.171),
        0.0208892,
        (0.0020678, 0.000598154, -0.0241957),
        Inertia(9.51077e-06, -7.41228e-08, -1.05256e-06, 6.4049e-06, -3.02325e-07, 4.97111e-06),
        NECK_PAN_LIMIT_DEG,
        source="V6; Webots range",
    )
    head2 = LinkSpec(
        "HEAD2",
        "HEAD1",
        "neck_tilt",
        "revolute",
        "Y",
        (0.008, 0.0, 0.0),
        0.0669886,
        (0.000529518, -0.000235576, 0.00394438),
        Inertia(3.20353e-05, -6.55641e-08, 5.0488e-06, 2.59511e-05, -4.54066e-08, 3.51472e-05),
        NECK_TILT_LIMIT_DEG,
        (Box((0.06, 0.07, 0.05), (0.0, 0.0, 0.02)),),
        source="V6; Webots range",
    )
    return root, (torso, *_arm_links("R"), *_arm_links("L"), head1, head2)


def _description() -> BipedDescription:
    pelvis, upper = _pelvis_and_upper_body()
    d = WALK_POSE_WEBOTS_DEG
    return BipedDescription(
        name="hoap2",
        hip_y=HIP_Y_M,
        thigh=THIGH_M,
        shank=SHANK_M,
        ankle_to_sole=ANKLE_TO_SOLE_M,
        sole_size=SOLE_SIZE_M,
        sole_centre_ahead=SOLE_CENTRE_AHEAD_M,
        sole_plate_thickness=SOLE_PLATE_THICKNESS_M,
        pad_radius=PAD_RADIUS_M,
        pad_offsets=SENSOR_OFFSETS_M,
        pad_names=SENSOR_NAMES,
        leg_limits_deg=tuple(_R_LEG_LIMITS[k] for k in LEG_JOINT_SUFFIXES),
        right_leg=tuple(MassProps(*LEG_MASS_PROPS[f"RLEG{i}"]) for i in range(1, 7)),
        left_leg=tuple(MassProps(*LEG_MASS_PROPS[f"LLEG{i}"]) for i in range(1, 7)),
        hip_box=_HIP_BOX,
        thigh_box=_THIGH_BOX,
        shank_box=_SHANK_BOX,
        foot_box=_FOOT_BOX,
        pelvis=pelvis,
        upper_body=upper,
        # the Webots walking crouch's arms (walk_pose): down, rolled outward, elbows bent
        rest_angles_deg=(
            ("rarm_shoulder_pitch", d["shoulder_pitch"]),
            ("rarm_shoulder_roll", -d["shoulder_roll"]),
            ("rarm_elbow", d["elbow"]),
            ("larm_shoulder_pitch", d["shoulder_pitch"]),
            ("larm_shoulder_roll", d["shoulder_roll"]),
            ("larm_elbow", d["elbow"]),
        ),
        max_torque=MAX_TORQUE_NM,
        max_velocity=MAX_VELOCITY_RAD_S,
    )


#: HOAP-2 as a :class:`~zmpbench.robots.model.BipedDescription`: the figures above, the single
#: source of the URDF builder and the kinematics.
HOAP2: BipedDescription = _description()
#: All links in URDF (and PyBullet index) order.
LINKS: tuple[LinkSpec, ...] = build_links(HOAP2)
LINKS_BY_NAME: dict[str, LinkSpec] = {lk.name: lk for lk in LINKS}
#: The 25 revolute joints in URDF order.
JOINT_NAMES: tuple[str, ...] = joint_names(LINKS)
#: Total mass (kg) = sum of the link masses above (7.12004 kg).
TOTAL_MASS_KG: float = float(sum(lk.mass for lk in LINKS))


def leg_joint_names(side: Literal["R", "L"]) -> tuple[str, ...]:
    """The six joint names of one leg, hip yaw first."""
    s = "r" if side == "R" else "l"
    return tuple(f"{s}leg_{k}" for k in LEG_JOINT_SUFFIXES)


def walk_pose() -> dict[str, float]:
    """The Webots example's walking crouch as model joint angles (rad), all other joints zero.

    Hip pitch -20 deg, knee 40 deg, ankle pitch -22 deg (not -20: the pelvis is pitched 2 deg
    forward, as on the real robot's start pose), shoulders 90 deg (arms down), shoulder roll
    -10/+10 deg (right/left, outward), elbows -25 deg.
    """
    d = WALK_POSE_WEBOTS_DEG
    q = dict.fromkeys(JOINT_NAMES, 0.0)
    for s in ("r", "l"):
        q[f"{s}leg_hip_pitch"] = math.radians(d["hip_pitch"])
        q[f"{s}leg_knee"] = math.radians(d["knee"])
        q[f"{s}leg_ankle_pitch"] = math.radians(d["ankle_pitch"])
        q[f"{s}arm_shoulder_pitch"] = math.radians(d["shoulder_pitch"])
        q[f"{s}arm_elbow"] = math.radians(d["elbow"])
    q["rarm_shoulder_roll"] = -math.radians(d["shoulder_roll"])
    q["larm_shoulder_roll"] = math.radians(d["shoulder_roll"])
    return q


def stand_pose() -> dict[str, float]:
    """Straight-legged standing pose (rad): all joints zero except the shoulders at 90 deg (arms down)."""
    q = dict.fromkeys(JOINT_NAMES, 0.0)
    q["rarm_shoulder_pitch"] = q["larm_shoulder_pitch"] = math.radians(90.0)
    return q
