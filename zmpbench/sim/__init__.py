"""Simulation of the walking controller on the PyBullet HOAP-2 (seed paper, Secs. III-IV).

* :mod:`zmpbench.sim.swing`: raised-cosine swing-foot interpolation.
* :mod:`zmpbench.sim.controller`: the open-loop controller (per-step T frames, CoM from a registered
  generator, pelvis from the CoM, closed-form leg IK).
* :mod:`zmpbench.sim.walk`: :func:`simulate_walk` runs PyBullet and records the measured signals.
* :mod:`zmpbench.sim.signals`: measured-signal processing (CoM jerk by a stated filter).
"""

from zmpbench.sim.signals import JerkFilter, com_jerk
from zmpbench.sim.walk import FallCriteria, Push, WalkResult, paper_plan, simulate_walk

__all__ = [
    "FallCriteria",
    "JerkFilter",
    "Push",
    "WalkResult",
    "com_jerk",
    "paper_plan",
    "simulate_walk",
]
