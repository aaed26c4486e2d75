"""Robot models used by zmpbench, found by name.

Everything outside a robot's own package reaches it through the :class:`Robot` interface
(:mod:`zmpbench.robots.base`) and :func:`get_robot`. Robots are registered through the
entry-point group ``zmpbench.robots`` (the built-in ``hoap2`` and ``long_leg`` too, so this
module imports none of them) or :func:`register_robot` at run time. Robot instances are
immutable, so :func:`get_robot` hands out one cached instance per name.

Shared, robot-neutral code: :mod:`~zmpbench.robots.model` (a biped's description and link
table), :mod:`~zmpbench.robots.kinematics` (leg FK/IK, whole-body CoM),
:mod:`~zmpbench.robots.urdf` (the URDF builder), :mod:`~zmpbench.robots.biped` (the
:class:`Robot` of a description) and :mod:`~zmpbench.robots.reach` (the footstep region).
"""

from __future__ import annotations

from zmpbench.errors import UnknownRobotError
from zmpbench.plugins import load_entry_points
from zmpbench.robots.base import (
    FootstepRegion,
    KinematicsError,
    Robot,
    Side,
    SoleGeometry,
    UnreachableError,
)

__all__ = [
    "ENTRY_POINT_GROUP",
    "FootstepRegion",
    "KinematicsError",
    "Robot",
    "Side",
    "SoleGeometry",
    "UnknownRobotError",
    "UnreachableError",
    "get_robot",
    "list_robots",
    "register_robot",
    "robot_class",
]

ENTRY_POINT_GROUP = "zmpbench.robots"
#: The robot :func:`get_robot` returns without a name.
DEFAULT_ROBOT = "hoap2"

_registry: dict[str, type[Robot]] = {}
_instances: dict[str, Robot] = {}
_entry_points_loaded = False


def register_robot(cls: type[Robot]) -> type[Robot]:
    """Register a robot class under ``cls.name`` (usable as a class decorator); replaces (and
    forgets the cached instance of) a robot of the same name."""
    if not (isinstance(cls, type) and issubclass(cls, Robot)):
        raise TypeError(f"{cls!r} is not a Robot subclass")
    if not cls.name:
        raise ValueError(f"{cls.__name__} has no name")
    _registry[cls.name] = cls
    _instances.pop(cls.name, None)
    return cls


def _load_entry_points() -> None:
    global _entry_points_loaded
    if not _entry_points_loaded:
        _entry_points_loaded = True
        load_entry_points(ENTRY_POINT_GROUP, _registry, Robot, "robot")


def list_robots() -> list[str]:
    """Names of every registered robot, sorted."""
    _load_entry_points()
    return sorted(_registry)


def robot_class(name: str) -> type[Robot]:
    """The class registered under ``name``; :class:`UnknownRobotError` lists the known ones."""
    _load_entry_points()
    if not isinstance(name, str):
        from zmpbench.errors import ParameterError

        raise ParameterError("robot", name, f"a robot name (str): one of {sorted(_registry)}")
    try:
        return _registry[name]
    except KeyError:
        raise UnknownRobotError(name, sorted(_registry)) from None


def get_robot(name: str = DEFAULT_ROBOT) -> Robot:
    """The robot registered under ``name`` (one cached, immutable instance per name)."""
    if not isinstance(name, str):
        robot_class(name)  # the typed error naming the value
    robot = _instances.get(name)
    if robot is None:
        robot = _instances[name] = robot_class(name)()
    return robot
