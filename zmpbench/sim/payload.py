"""Model mismatch by a payload: a point mass fixed to one link of the simulated body (issue 13,
section 2), which the controller and the generator do not know.

The payload enters the URDF both engines load (:func:`payload_urdf`): the link's inertial
becomes the combination of its own and the payload's (:func:`combined_inertial`: masses add,
the CoM is the mass-weighted mean, the inertia about the new CoM by the parallel-axis theorem; the
payload a point mass). The engines then simulate the heavier body as any other, PyBullet with
``URDF_USE_INERTIA_FROM_FILE`` and MuJoCo through its URDF parser; the walking controller keeps
the robot's own model (:func:`simulated_robot` hands the engines a copy of the robot whose
``urdf_path`` is the payload's URDF).
"""

from __future__ import annotations

import contextlib
import copy
import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from zmpbench.errors import ParameterError
from zmpbench.frames import rpy_matrix


def combined_inertial(
    mass: float, com: Sequence[float], inertia: np.ndarray, payload: float, at: Sequence[float]
) -> tuple[float, np.ndarray, np.ndarray]:
    """A body (``mass`` [kg], ``com`` (3,) [m], ``inertia`` 3x3 about its CoM [kg m^2], all in
    one frame) with a point mass ``payload`` [kg] at ``at`` (3,): the total mass, CoM and
    inertia about the new CoM, in the same frame."""
    c0, p = np.asarray(com, dtype=float), np.asarray(at, dtype=float)
    total = mass + payload
    c = (mass * c0 + payload * p) / total

    def shift(m: float, d: np.ndarray) -> np.ndarray:
        return m * (float(d @ d) * np.eye(3) - np.outer(d, d))

    return total, c, np.asarray(inertia, float) + shift(mass, c0 - c) + shift(payload, p - c)


def _floats(text: str | None, default: str) -> list[float]:
    return [float(v) for v in (text or default).split()]


def payload_urdf(urdf_path: str | Path, link: str, mass: float, offset: Sequence[float]) -> str:
    """A temporary copy of ``urdf_path`` whose ``link`` carries a point mass ``mass`` [kg] at
    ``offset`` (3,) [m] in the link's frame (module docstring); the caller deletes the file. A
    link not in the URDF is a :class:`ParameterError` listing the links."""
    tree = ET.parse(urdf_path)
    links = {el.get("name"): el for el in tree.getroot().findall("link")}
    el = links.get(link)
    if el is None:
        raise ParameterError("disturbances.payload_link", link, f"a link among {sorted(links)}")
    inertial = el.find("inertial")
    if inertial is None:
        inertial = ET.SubElement(el, "inertial")
    origin = inertial.find("origin")
    m_el = inertial.find("mass")
    i_el = inertial.find("inertia")
    m0 = 0.0 if m_el is None else float(m_el.get("value", "0"))
    c0 = np.array(_floats(None if origin is None else origin.get("xyz"), "0 0 0"))
    rot = rpy_matrix(*_floats(None if origin is None else origin.get("rpy"), "0 0 0"))
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    v = dict.fromkeys(names, 0.0)
    if i_el is not None:
        v.update({k: float(i_el.get(k, "0")) for k in names})
    i_local = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                        [v["ixz"], v["iyz"], v["izz"]]])  # fmt: skip
    total, com, inertia = combined_inertial(m0, c0, rot @ i_local @ rot.T, mass, offset)
    for child in list(inertial):
        inertial.remove(child)
    ET.SubElement(inertial, "origin", xyz=" ".join(repr(float(x)) for x in com), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=repr(float(total)))
    ET.SubElement(inertial, "inertia", **{
        k: repr(float(inertia[i, j])) for k, (i, j) in zip(
            names, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)), strict=True
        )
    })  # fmt: skip
    fd, path = tempfile.mkstemp(suffix=".urdf", prefix="zmpbench_payload_")
    with os.fdopen(fd, "wb") as fh:
        tree.write(fh)
    return path


@contextlib.contextmanager
def simulated_robot(robot: Any, disturbances: Any) -> Iterator[Any]:
    """The robot the engines simulate: ``robot`` itself without a payload, else a shallow copy
    whose ``urdf_path`` is the payload's URDF (deleted on exit). ``disturbances``: the
    :class:`~zmpbench.sim.settings.DisturbanceSettings`."""
    if disturbances.payload_kg == 0.0:
        yield robot
        return
    path = payload_urdf(
        robot.urdf_path, disturbances.payload_link, disturbances.payload_kg,
        disturbances.payload_offset_m,
    )  # fmt: skip
    try:
        heavy = copy.copy(robot)
        object.__setattr__(heavy, "urdf_path", Path(path))
        yield heavy
    finally:
        with contextlib.suppress(OSError):
            os.remove(path)
