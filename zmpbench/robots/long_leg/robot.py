"""The long-leg variant behind the :class:`~zmpbench.robots.base.Robot` seam, registered as
``"long_leg"`` (package docstring)."""

from __future__ import annotations

from zmpbench.robots.biped import BipedRobot
from zmpbench.robots.long_leg.build_urdf import URDF_PATH
from zmpbench.robots.long_leg.description import LONG_LEG


class LongLeg(BipedRobot):
    """HOAP-2 with 0.12 m thigh and shank, the same crouch angles as HOAP-2."""

    name = "long_leg"

    def __init__(self) -> None:
        super().__init__(LONG_LEG, URDF_PATH)
