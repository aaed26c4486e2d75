"""Lock joints of a URDF as fixed joints at given angles (``servo.lock_upper_body``).

A walk holds the arms, head and waist at their standing angles for its whole length, yet each is a
position servo that the engine's constraint solver iterates over at every step (25 servos where the
walk moves 12; on MuJoCo also 13 degrees of freedom more in every factorisation). Both engines load
the same locked copy (PyBullet through ``loadURDF``, MuJoCo through its URDF parser). :func:`locked_urdf` writes a copy of the robot's URDF in which those joints are
``fixed`` at their angles: the revolute joint's rotation about its axis becomes the fixed joint's
origin rotation, the links, masses and inertias are untouched, so the model (total mass, CoM of
any pose with those angles) is the same. The world then reports the locked joints at their fixed
angles with zero velocity and torque. :func:`check_locked` checks the mapping of joints to angles.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from zmpbench.checks import as_float
from zmpbench.errors import ParameterError


def _floats(text: str | None, default: str) -> list[float]:
    return [float(v) for v in (text or default).split()]


def locked_urdf(urdf_path: str | Path, angles: Mapping[str, float]) -> str:
    """A temporary copy of ``urdf_path`` with each joint of ``angles`` fixed at its angle [rad];
    the caller deletes the file once loaded. Each must be a revolute joint whose origin has no
    rotation and whose axis is a coordinate axis (as :mod:`zmpbench.robots.urdf` writes them)."""
    tree = ET.parse(urdf_path)
    root = tree.getroot()
    joints = {j.get("name"): j for j in root.findall("joint")}
    for name, q in angles.items():
        joint = joints.get(name)
        if joint is None or joint.get("type") != "revolute":
            raise ParameterError("locked joint", name, f"a revolute joint of {urdf_path}")
        origin = joint.find("origin")
        if origin is None:
            origin = ET.SubElement(joint, "origin", xyz="0 0 0", rpy="0 0 0")
        if any(v != 0.0 for v in _floats(origin.get("rpy"), "0 0 0")):
            raise ParameterError("locked joint", name, "a joint whose origin has no rotation")
        axis_el = joint.find("axis")
        axis = _floats(None if axis_el is None else axis_el.get("xyz"), "1 0 0")
        nonzero = [i for i, a in enumerate(axis) if a != 0.0]
        if len(nonzero) != 1 or abs(axis[nonzero[0]]) != 1.0:
            raise ParameterError("locked joint", name, "a joint about a coordinate axis")
        rpy = [0.0, 0.0, 0.0]
        rpy[nonzero[0]] = float(q) * axis[nonzero[0]]
        origin.set("rpy", " ".join(repr(v) for v in rpy))
        joint.set("type", "fixed")
        for tag in ("axis", "limit", "dynamics"):
            for el in joint.findall(tag):
                joint.remove(el)
    fd, path = tempfile.mkstemp(suffix=".urdf", prefix="zmpbench_locked_")
    with os.fdopen(fd, "wb") as fh:
        tree.write(fh)
    return path


def upper_body_angles(robot: Any, pose: Mapping[str, float] | None = None) -> dict[str, float]:
    """The joints ``servo.lock_upper_body`` locks (all but the legs') at their angles in
    ``pose`` (default the robot's standing pose)."""
    pose = dict(robot.standing_pose() if pose is None else pose)
    legs = set(robot.leg_joint_names("R") + robot.leg_joint_names("L"))
    return {n: float(pose[n]) for n in robot.joint_names if n not in legs}


def check_locked(locked: Mapping[str, float] | None, robot: Any) -> dict[str, float]:
    """The locked joints' angles, checked: joint names of ``robot``, finite angles [rad]."""
    if locked is None:
        return {}
    if not isinstance(locked, Mapping):
        raise ParameterError("locked_joints", locked, "a mapping of joint names to angles [rad]")
    out = {}
    for name, q in locked.items():
        if name not in robot.joint_names:
            raise ParameterError(
                "locked_joints", name, f"joint names among {list(robot.joint_names)}"
            )
        out[name] = as_float(f"locked_joints[{name!r}]", q, ParameterError)
    return out
