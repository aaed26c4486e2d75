"""PyBullet bodies of a :class:`~zmpbench.terrain.base.Terrain` (the simulation's face).

The terrain description (:mod:`zmpbench.terrain.base`) imports no physics engine; this module is
the one place that turns it into PyBullet geometry, for the PyBullet world
(:class:`zmpbench.robots.hoap2.world.HoapWorld`, through :meth:`Terrain.build
<zmpbench.terrain.base.Terrain.build>`) and the ray-cast tests.
"""

from __future__ import annotations

from typing import Any

import pybullet as p

from zmpbench.terrain.base import Terrain


def build_terrain(
    terrain: Terrain, client: Any, lateral_friction: float = 1.0, restitution: float = 0.0
) -> tuple[int, ...]:
    """Create ``terrain`` in a PyBullet client; returns the static body ids (ground plane first
    when there is one).

    The ground plane is one ``GEOM_PLANE`` body at ``ground_height``; the blocks are one static
    compound body (``createCollisionShapeArray``) with the same boxes, and a matching visual.
    ``lateral_friction`` and ``restitution`` are set on every body.
    """
    ids: list[int] = []
    if terrain.ground_height is not None:
        shape = client.createCollisionShape(p.GEOM_PLANE)
        vis = client.createVisualShape(
            p.GEOM_BOX, halfExtents=(30.0, 30.0, 0.0005), rgbaColor=terrain.ground_rgba,
            visualFramePosition=(0.0, 0.0, -0.0005),
        )  # fmt: skip
        ids.append(
            client.createMultiBody(
                baseMass=0.0,
                baseCollisionShapeIndex=shape,
                baseVisualShapeIndex=vis,
                basePosition=(0.0, 0.0, terrain.ground_height),
            )
        )
    if terrain.blocks:
        blocks = terrain.blocks
        n = len(blocks)
        ext = [list(b.half_extents) for b in blocks]
        pos = [list(b.center) for b in blocks]
        orn = [list(p.getQuaternionFromEuler((b.roll, b.pitch, b.yaw))) for b in blocks]
        shape = client.createCollisionShapeArray(
            [p.GEOM_BOX] * n,
            halfExtents=ext,
            collisionFramePositions=pos,
            collisionFrameOrientations=orn,
        )
        vis = client.createVisualShapeArray(
            [p.GEOM_BOX] * n,
            halfExtents=ext,
            visualFramePositions=pos,
            visualFrameOrientations=orn,
            rgbaColors=[list(b.rgba) for b in blocks],
        )
        ids.append(
            client.createMultiBody(
                baseMass=0.0, baseCollisionShapeIndex=shape, baseVisualShapeIndex=vis
            )
        )
    for body in ids:
        client.changeDynamics(body, -1, lateralFriction=lateral_friction, restitution=restitution)
    return tuple(ids)
