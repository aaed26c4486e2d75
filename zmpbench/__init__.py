"""zmpbench: humanoid walking pattern generators side by side.

Data flow: :class:`FootstepPlan` -> :func:`zmp_reference` -> a generator from
:func:`get_generator` -> :class:`Trajectory` -> ``analysis`` metrics -> tables and figures.
"""

from zmpbench.errors import (
    CapabilityError,
    JerkBoundError,
    ParameterError,
    PlanError,
    SolverError,
    UnknownGeneratorError,
    UnknownNameError,
    ValidationError,
    ZmpBenchError,
)
from zmpbench.jerk_bound import dsp_duration, max_zmp_speed
from zmpbench.lipm import GRAVITY, LIPM, CartTable
from zmpbench.plan import FootShape, Footstep, FootstepPlan
from zmpbench.reference import ZmpReference, polygon_halfspaces, polygon_margin, zmp_reference
from zmpbench.registry import (
    Capabilities,
    CoMState,
    CoMStates,
    GeneratorSession,
    PatternGenerator,
    generator_class,
    get_generator,
    list_generators,
    register,
)
from zmpbench.trajectory import Trajectory

__version__ = "0.1.0"

__all__ = [
    "GRAVITY",
    "LIPM",
    "CapabilityError",
    "Capabilities",
    "CartTable",
    "CoMState",
    "CoMStates",
    "GeneratorSession",
    "FootShape",
    "Footstep",
    "FootstepPlan",
    "JerkBoundError",
    "ParameterError",
    "PatternGenerator",
    "PlanError",
    "SolverError",
    "Trajectory",
    "UnknownGeneratorError",
    "UnknownNameError",
    "ValidationError",
    "ZmpBenchError",
    "ZmpReference",
    "dsp_duration",
    "generator_class",
    "get_generator",
    "list_generators",
    "max_zmp_speed",
    "polygon_halfspaces",
    "polygon_margin",
    "register",
    "zmp_reference",
]
