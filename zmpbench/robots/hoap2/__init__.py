"""HOAP-2 model: figures, generated URDF, kinematics, PyBullet world, force sensors, recorded-walk replay.

See ``docs/hoap2_model.md`` for the model's choices. Units: m, kg, s, rad, N, N m.
"""

from zmpbench.robots.hoap2.kinematics import (
    KinematicsError,
    UnreachableError,
    leg_fk,
    leg_ik,
    link_poses,
    whole_body_com,
)
from zmpbench.robots.hoap2.params import (
    ANKLE_TO_SOLE_M,
    JOINT_NAMES,
    SENSOR_NAMES,
    SENSOR_OFFSETS_M,
    SOLE_CENTRE_AHEAD_M,
    SOLE_SIZE_M,
    TOTAL_MASS_KG,
    leg_joint_names,
    stand_pose,
    walk_pose,
)
from zmpbench.robots.hoap2.sensors import ZmpReading, contact_zmp, foot_forces, sensor_zmp
from zmpbench.robots.hoap2.world import URDF_PATH, HoapWorld

__all__ = [
    "ANKLE_TO_SOLE_M",
    "JOINT_NAMES",
    "SENSOR_NAMES",
    "SENSOR_OFFSETS_M",
    "SOLE_CENTRE_AHEAD_M",
    "SOLE_SIZE_M",
    "TOTAL_MASS_KG",
    "URDF_PATH",
    "HoapWorld",
    "KinematicsError",
    "UnreachableError",
    "ZmpReading",
    "contact_zmp",
    "foot_forces",
    "leg_fk",
    "leg_ik",
    "leg_joint_names",
    "link_poses",
    "sensor_zmp",
    "stand_pose",
    "walk_pose",
    "whole_body_com",
]
