"""The physics engines a walk can run on, by the name of ``WalkSettings.engine``.

Each engine is a :class:`~zmpbench.sim.world.World` subclass with a ``from_settings``
constructor; :func:`make_world` is the one place that picks it. Adding an engine: its world
module in ``zmpbench/sim/``, one line in :data:`ENGINES`, and the name in
:data:`zmpbench.sim.settings.ENGINES`.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from zmpbench.sim.settings import WalkSettings
from zmpbench.sim.world import World

#: Engine name -> "module:class" of its world (imported on first use).
ENGINES: dict[str, str] = {
    "pybullet": "zmpbench.sim.pybullet_world:PyBulletWorld",
    "mujoco": "zmpbench.sim.mujoco_world:MuJoCoWorld",
}


def make_world(
    settings: WalkSettings, robot: Any, terrain: Any = None, gui: bool = False, pose: Any = None
) -> World:
    """The world of ``settings.engine`` with ``robot`` on ``terrain`` (None: flat ground).
    ``pose``: the walk's initial joint angles, where ``servo.lock_upper_body`` fixes the joints
    that are not the legs' (default the robot's standing pose)."""
    module, cls = ENGINES[settings.engine].split(":")
    world_cls = getattr(import_module(module), cls)
    return world_cls.from_settings(settings, robot, terrain, gui, pose=pose)
