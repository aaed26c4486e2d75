"""The long-leg variant's figures (package docstring): HOAP-2 with 0.12 m thigh and shank."""

from __future__ import annotations

from zmpbench.robots.hoap2.params import HOAP2
from zmpbench.robots.model import BipedDescription

THIGH_M = 0.12
SHANK_M = 0.12

#: The long-leg variant as a :class:`~zmpbench.robots.model.BipedDescription`.
LONG_LEG: BipedDescription = HOAP2.with_legs("long_leg", thigh=THIGH_M, shank=SHANK_M)
