"""Terrains: one piecewise-planar description for the planner and PyBullet (seed paper, Sec. IV).

``list_terrains()`` gives the registered names; ``get_terrain(name, **params)`` builds one (an
unknown name raises :class:`UnknownTerrainError` listing the known ones; bad parameters raise
:class:`TerrainError` naming the limit). See ``docs/terrain.md``.

>>> from zmpbench.terrain import get_terrain
>>> t = get_terrain("stairs_up", height=0.03, length=0.125)
>>> round(float(t.height(0.5, 0.0)), 3)
0.06
"""

from __future__ import annotations

from collections.abc import Callable

from zmpbench.terrain import named
from zmpbench.terrain.base import Block, Terrain, TerrainError, UnknownTerrainError

#: name -> factory (keyword parameters with defaults; see :mod:`zmpbench.terrain.named`).
TERRAINS: dict[str, Callable[..., Terrain]] = {
    "flat": named.flat,
    "slope_up": named.slope_up,
    "slope_down": named.slope_down,
    "slope_transition": named.slope_transition,
    "stairs_up": named.stairs_up,
    "stairs_down": named.stairs_down,
    "rough": named.rough,
}


def list_terrains() -> list[str]:
    """The registered terrain names, sorted."""
    return sorted(TERRAINS)


def get_terrain(name: str, **params) -> Terrain:
    """Build the terrain registered as ``name`` with ``params`` (the factory's keywords).

    Raises:
        UnknownTerrainError: no terrain of that name (the message lists the known names).
        TerrainError: a parameter is out of range, or not a parameter of that terrain.
    """
    try:
        factory = TERRAINS[name]
    except (KeyError, TypeError):
        raise UnknownTerrainError(str(name), list_terrains()) from None
    import inspect

    accepted = list(inspect.signature(factory).parameters)
    unknown = sorted(set(params) - set(accepted) - {"name"})
    if unknown or "name" in params:
        raise TerrainError(f"{name} parameter", (unknown or ["name"])[0], f"one of {accepted}")
    return factory(**params)


__all__ = [
    "Block",
    "TERRAINS",
    "Terrain",
    "TerrainError",
    "UnknownTerrainError",
    "get_terrain",
    "list_terrains",
]
