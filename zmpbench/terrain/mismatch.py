"""Terrain the planner does not know: the simulated surface beyond a line ``x = x0`` is the
planned one tilted by a slope error and raised by a step-height error (issue 13, section 2).

:func:`mismatched_terrain` returns the terrain the engines build; the planner and the controller
keep the planned one. Beyond ``x0`` every point ``p`` of the planned surface moves to ::

    p' = q + Ry(-slope) (p - q) + (0, 0, step),    q = (x0, 0, z0)

(a rigid motion of the whole region: a rotation about the line through ``q`` along y, so that
the surface rises by ``tan(slope)`` per metre along +x, then a vertical shift), with ``z0`` the
planned ground height (or the planned surface's at ``(x0, 0)`` without a ground plane). The
surface before ``x0`` is the planned one. On flat ground that is an unplanned step of ``step``
at ``x0`` followed by an unplanned ramp of ``slope``; on stairs or slopes, each feature beyond
``x0`` is ``step`` higher and ``slope`` steeper than planned.

The ground plane cannot tilt, so with a ground plane the result has the plane
:data:`DROP_M` lower and two wide blocks in its stead: one before ``x0`` at the planned ground
height, one after it, moved as above. A block of the planned terrain that straddles ``x0`` has
no single motion: a :class:`~zmpbench.terrain.TerrainError` names ``x0``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from zmpbench.checks import as_float
from zmpbench.frames import matrix_rpy, rot_y
from zmpbench.terrain.base import Block, Terrain, TerrainError

#: How far below the planned ground the ground plane goes when the terrain is changed [m].
DROP_M = 1.0
#: Length and half width of the two ground blocks that replace the plane [m].
GROUND_BLOCK_LENGTH_M = 50.0
GROUND_BLOCK_HALF_WIDTH_M = 5.0
GROUND_BLOCK_DEPTH_M = 0.5


def _moved(block: Block, pivot: np.ndarray, r: np.ndarray, step: float) -> Block:
    center = pivot + r @ (np.asarray(block.center) - pivot) + np.array([0.0, 0.0, step])
    roll, pitch, yaw = matrix_rpy(r @ block.rotation)
    return Block(tuple(center), block.half_extents, roll, pitch, yaw, block.rgba)


def _ground_block(x0: float, x1: float, top: float, rgba: Any) -> Block:
    hz = GROUND_BLOCK_DEPTH_M / 2.0
    return Block(
        ((x0 + x1) / 2.0, 0.0, top - hz),
        ((x1 - x0) / 2.0, GROUND_BLOCK_HALF_WIDTH_M, hz),
        rgba=rgba,
    )


def mismatched_terrain(
    terrain: Terrain | None, step_m: float, slope_deg: float, x0: float
) -> Terrain | None:
    """The simulated terrain (module docstring); ``terrain`` itself when both errors are 0.
    ``None`` (the flat plane) is the flat terrain. Errors are named by their settings
    (``disturbances.terrain_step_m`` ...)."""
    from zmpbench.terrain.named import flat

    step = as_float("disturbances.terrain_step_m", step_m, TerrainError)
    slope = as_float("disturbances.terrain_slope_deg", slope_deg, TerrainError)
    x0 = as_float("disturbances.terrain_error_x_m", x0, TerrainError)
    if step == 0.0 and slope == 0.0:
        return terrain
    planned = flat() if terrain is None else terrain
    if planned.ground_height is not None:
        z0 = planned.ground_height
    else:
        z0 = float(planned.height(x0, 0.0))
        if not math.isfinite(z0):
            raise TerrainError(
                "disturbances.terrain_error_x_m", x0, f"an x over the surface of {planned.name}"
            )
    pivot = np.array([x0, 0.0, z0])
    r = rot_y(-math.radians(slope))
    blocks = []
    for i, b in enumerate(planned.blocks):
        lo, hi = Terrain("one", blocks=(b,), ground_height=None).x_extent
        if hi <= x0:
            blocks.append(b)
        elif lo >= x0:
            blocks.append(_moved(b, pivot, r, step))
        else:
            raise TerrainError(
                "disturbances.terrain_error_x_m", x0,
                f"an x outside every block of {planned.name} (block {i} spans "
                f"[{lo:.4g}, {hi:.4g}] m)",
            )  # fmt: skip
    ground = planned.ground_height
    if ground is not None:
        length = GROUND_BLOCK_LENGTH_M
        before = _ground_block(x0 - length, x0, ground, planned.ground_rgba)
        after = _moved(_ground_block(x0, x0 + length, ground, planned.ground_rgba), pivot, r, step)
        blocks = [before, after, *blocks]
        ground = ground - DROP_M - abs(step)
    params = {
        **dict(planned.params),
        "step_error_m": step,
        "slope_error_deg": slope,
        "error_x_m": x0,
    }
    return Terrain(
        name=planned.name, blocks=tuple(blocks), ground_height=ground, params=params,
        treads=planned.treads, walk_end=planned.walk_end, ground_rgba=planned.ground_rgba,
    )  # fmt: skip
