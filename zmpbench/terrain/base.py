"""One terrain description with two faces: the planner's surface queries and PyBullet's geometry.

This module is the description and imports no physics engine (``import zmpbench.terrain`` works
without PyBullet); the PyBullet bodies are built by :mod:`zmpbench.terrain.pybullet_geometry`.

A :class:`Terrain` is piecewise planar. Its single source of truth is a tuple of
:class:`Block` s (oriented boxes) and an optional infinite horizontal ground plane. The walking
surface is, at every (x, y), the highest *top face* (the box's +z face) over that point, or the
ground plane where no top face is higher:

* the planner asks :meth:`Terrain.height` and :meth:`Terrain.normal` (vectorised, metres, world
  frame; the normal is the unit upward normal of the face that wins);
* the simulation asks :func:`zmpbench.terrain.pybullet_geometry.build_terrain` (or
  :meth:`Terrain.build`, which calls it), which makes PyBullet collision geometry (one static
  compound body of the same boxes, plus a ``GEOM_PLANE`` body for the ground) from the very same
  blocks.

The two faces agree wherever only top faces are exposed from above. The named terrains
(:mod:`zmpbench.terrain.named`) are built so that this holds: stair risers are vertical (no area
seen from above), a tilted slope block's end faces are buried under its neighbours. Tests cast
rays (``rayTestBatch``) onto the built geometry at random seeded points of every terrain and compare.

Conventions: metres and radians, world frame W (x forward, y left, z up). A block's orientation is
``Rz(yaw) Ry(pitch) Rx(roll)`` (as :func:`zmpbench.frames.rpy_matrix`), so a slope rising along +x
has a *negative* pitch.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from zmpbench.checks import (
    MAX_COORDINATE_M,
    as_float,
    finite_vector,
    in_range,
    sequence,
)
from zmpbench.errors import ParameterError, UnknownNameError
from zmpbench.frames import rpy_matrix


class TerrainError(ParameterError):
    """A terrain parameter is out of range (negative height, unreachable slope, short tread...)."""


class UnknownTerrainError(UnknownNameError):
    """No terrain is registered under the requested name (``name``, ``known`` as attributes)."""

    kind = "terrain"


#: Default colours (RGBA) of the rendered geometry.
GROUND_RGBA = (0.78, 0.80, 0.82, 1.0)
BLOCK_RGBA = (0.55, 0.62, 0.72, 1.0)
#: Most blocks and treads of one terrain (the named terrains have at most 102 blocks; every
#: surface query loops over the blocks).
MAX_BLOCKS = 10_000


def _rgba(name: str, value: object) -> tuple[float, float, float, float]:
    rgba = finite_vector(name, value, 4, TerrainError)
    if not all(0.0 <= c <= 1.0 for c in rgba):
        raise TerrainError(name, value, "4 numbers (r, g, b, a) in [0, 1]")
    return rgba  # type: ignore[return-value]


def _coordinate(name: str, value: object) -> float:
    return in_range(name, value, -MAX_COORDINATE_M, MAX_COORDINATE_M, error=TerrainError)


def _query(name: str, value: object) -> np.ndarray:
    """A query coordinate (array): real numbers; NaN and infinities are allowed (no surface)."""
    if isinstance(value, (str, bytes)) or value is None:
        raise TerrainError(name, value, "real numbers (an array of coordinates [m])")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise TerrainError(name, type(value).__name__, "real numbers [m]") from None
    if arr.dtype.kind not in "iuf":
        raise TerrainError(name, value, "real numbers (an array of coordinates [m])")
    return arr.astype(float, copy=False)


@dataclass(frozen=True)
class Block:
    """An oriented box whose top face (its +z face) is part of the walking surface.

    Attributes:
        center: box centre in the world (x, y, z) [m].
        half_extents: half sizes along the box's own x, y, z axes [m], each > 0.
        roll, pitch, yaw: orientation ``Rz(yaw) Ry(pitch) Rx(roll)`` [rad]; ``|roll|, |pitch|``
            < pi/2 so the top face faces up.
        rgba: colour for rendering.
    """

    center: tuple[float, float, float]
    half_extents: tuple[float, float, float]
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    rgba: tuple[float, float, float, float] = BLOCK_RGBA

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "center",
            finite_vector("block.center", self.center, 3, TerrainError, bound=MAX_COORDINATE_M),
        )
        he = finite_vector("block.half_extents", self.half_extents, 3, TerrainError)
        for i, v in enumerate(he):
            in_range(f"block.half_extents[{i}]", v, 0.0, MAX_COORDINATE_M, low_open=True,
                     error=TerrainError)  # fmt: skip
        object.__setattr__(self, "half_extents", he)
        for name in ("roll", "pitch"):
            a = as_float(f"block.{name}", getattr(self, name), TerrainError)
            if not abs(a) < math.pi / 2 - 1e-6:
                raise TerrainError(
                    f"block.{name}", a, "|angle| < pi/2 rad", "the top face must face up"
                )
            object.__setattr__(self, name, a)
        object.__setattr__(self, "yaw", as_float("block.yaw", self.yaw, TerrainError))
        object.__setattr__(self, "rgba", _rgba("block.rgba", self.rgba))

    @property
    def rotation(self) -> np.ndarray:
        """The box's axes in the world, 3x3."""
        return rpy_matrix(self.roll, self.pitch, self.yaw)

    @property
    def top_normal(self) -> np.ndarray:
        """Unit upward normal of the top face, (3,)."""
        return self.rotation[:, 2].copy()

    def top_face(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Top-face height over world points (x, y) (arrays of one shape) [m].

        Returns ``(z, inside, edge)``: the height of the top face's plane over each point, whether
        the point's vertical line meets the face itself, and the distance from the point to the
        face's boundary measured in the face [m] (negative outside).
        """
        r = self.rotation
        c = np.asarray(self.center)
        hx, hy, hz = self.half_extents
        top = c + r[:, 2] * hz
        a = r[:2, :2]
        d = np.stack([np.asarray(x, float) - top[0], np.asarray(y, float) - top[1]], axis=-1)
        uv = np.linalg.solve(a, d.reshape(-1, 2).T).T.reshape(d.shape)
        u, v = uv[..., 0], uv[..., 1]
        z = top[2] + r[2, 0] * u + r[2, 1] * v
        edge = np.minimum(hx - np.abs(u), hy - np.abs(v))
        return z, edge >= 0.0, edge


@dataclass(frozen=True)
class Terrain:
    """A piecewise-planar terrain: blocks and an optional ground plane (module docstring).

    Attributes:
        name: the registered name (``"stairs_up"``...).
        blocks: the boxes whose top faces form the surface.
        ground_height: height of an infinite horizontal ground plane [m]; ``None``: no plane
            (points outside every block then have no surface).
        params: the parameters the terrain was made with (for the record and the JSON).
        treads: x intervals ``(start, end)`` [m] along the walking line where a footstep must lie
            entirely inside one interval and be centred on it (stairs, stepping tiles); empty for
            continuous terrains.
        walk_end: x [m] a walk across the terrain should reach (past its last feature).
        ground_rgba: colour of the ground plane when rendered.
    """

    name: str
    blocks: tuple[Block, ...] = ()
    ground_height: float | None = 0.0
    params: Mapping[str, Any] = field(default_factory=dict)
    treads: tuple[tuple[float, float], ...] = ()
    walk_end: float = 1.0
    ground_rgba: tuple[float, float, float, float] = GROUND_RGBA

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise TerrainError("name", self.name, "a non-empty name (str)")
        blocks = tuple(sequence("blocks", self.blocks, "a sequence of Blocks", MAX_BLOCKS,
                                TerrainError))  # fmt: skip
        for i, b in enumerate(blocks):
            if not isinstance(b, Block):
                raise TerrainError(f"blocks[{i}]", type(b).__name__, "a Block")
        object.__setattr__(self, "blocks", blocks)
        if self.ground_height is None and not blocks:
            raise TerrainError("ground_height", None, "a height [m] when there are no blocks")
        if self.ground_height is not None:
            object.__setattr__(
                self, "ground_height", _coordinate("ground_height", self.ground_height)
            )
        if not isinstance(self.params, Mapping):
            raise TerrainError("params", self.params, "a mapping of the terrain's parameters")
        object.__setattr__(self, "params", dict(self.params))
        treads = sequence("treads", self.treads, "a sequence of (start, end) x intervals [m]",
                          MAX_BLOCKS, TerrainError)  # fmt: skip
        checked = []
        for i, t in enumerate(treads):
            a, b = finite_vector(f"treads[{i}]", t, 2, TerrainError, bound=MAX_COORDINATE_M)
            if not a < b:
                raise TerrainError(f"treads[{i}]", t, "an interval (start, end) with start < end")
            checked.append((a, b))
        object.__setattr__(self, "treads", tuple(checked))
        object.__setattr__(self, "walk_end", _coordinate("walk_end", self.walk_end))
        object.__setattr__(self, "ground_rgba", _rgba("ground_rgba", self.ground_rgba))

    # -- the planner's face ------------------------------------------------------------------
    def surface(
        self, x: np.ndarray | float, y: np.ndarray | float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Height [m], unit upward normal (..., 3) and the index of the winning face.

        The index is the block's position in :attr:`blocks`, or -1 for the ground plane. Where no
        face exists (no ground plane, outside every block) the height is NaN, the normal NaN and
        the index -2.
        """
        qx, qy = _query("x", x), _query("y", y)
        try:
            xa, ya = np.broadcast_arrays(qx, qy)
        except ValueError:
            raise TerrainError(
                "(x, y)", (np.shape(x), np.shape(y)), "shapes that broadcast"
            ) from None
        best = np.full(xa.shape, -np.inf)
        idx = np.full(xa.shape, -2, dtype=int)
        if self.ground_height is not None:
            best[...] = self.ground_height
            idx[...] = -1
        for i, b in enumerate(self.blocks):
            z, inside, _ = b.top_face(xa, ya)
            win = inside & (z > best + 1e-12)
            best = np.where(win, z, best)
            idx = np.where(win, i, idx)
        normals = np.full(xa.shape + (3,), np.nan)
        normals[idx == -1] = (0.0, 0.0, 1.0)
        for i, b in enumerate(self.blocks):
            normals[idx == i] = b.top_normal
        idx = np.where(np.isfinite(xa) & np.isfinite(ya), idx, -2)  # NaN, inf: no surface
        normals[idx == -2] = np.nan
        best = np.where(idx == -2, np.nan, best)
        return best, normals, idx

    def height(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray | float:
        """Surface height at world (x, y) [m] (NaN where there is no surface)."""
        z = self.surface(x, y)[0]
        return float(z) if z.ndim == 0 else z

    def normal(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Unit upward surface normal at world (x, y), shape (..., 3)."""
        return self.surface(x, y)[1]

    def gradient_angles(self, x: float, y: float, yaw: float = 0.0) -> tuple[float, float]:
        """(roll, pitch) [rad] of a foot with heading ``yaw`` lying flat on the surface at (x, y).

        The foot's orientation is ``Rz(yaw) Ry(pitch) Rx(roll)`` with its z axis the surface
        normal (:mod:`zmpbench.frames`). In the foot's heading frame the normal is
        ``n' = Rz(-yaw) n``; then ``pitch = atan2(n'_x, n'_z)`` and
        ``roll = -asin(n'_y)``, exactly ``Ry(pitch) Rx(roll) e_z = n'``.
        """
        yaw = as_float("yaw", yaw, TerrainError)
        n = self.normal(x, y)
        if np.shape(n) != (3,):
            raise TerrainError("(x, y)", (x, y), "one point (two numbers)")
        if not np.all(np.isfinite(n)):
            raise TerrainError("(x, y)", (x, y), "a point over the terrain's surface")
        c, s = math.cos(yaw), math.sin(yaw)
        nx, ny, nz = c * n[0] + s * n[1], -s * n[0] + c * n[1], n[2]
        return -math.asin(max(-1.0, min(1.0, ny))), math.atan2(nx, nz)

    def edge_distance(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Distance from (x, y) to the boundary of the winning top face [m] (inf on the ground).

        Used to keep footsteps and test points away from edges and creases.
        """
        _, _, idx = self.surface(x, y)
        xa, ya = np.broadcast_arrays(_query("x", x), _query("y", y))
        out = np.full(xa.shape, np.inf)
        for i, b in enumerate(self.blocks):
            _, _, e = b.top_face(xa, ya)
            out = np.where(idx == i, e, out)
            # a block top just outside the point also bounds the ground/other faces
            near = (idx != i) & (np.abs(e) < out)
            out = np.where(near, np.abs(e), out)
        return out

    @property
    def x_extent(self) -> tuple[float, float]:
        """The blocks' extent along x [m] (the part of the terrain that is not plain ground)."""
        if not self.blocks:
            return (0.0, 0.0)
        lo, hi = math.inf, -math.inf
        for b in self.blocks:
            corners = np.array(
                [[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float
            ) * np.asarray(b.half_extents)
            xs = (corners @ b.rotation.T)[:, 0] + b.center[0]
            lo, hi = min(lo, xs.min()), max(hi, xs.max())
        return (float(lo), float(hi))

    # -- the simulation's face ---------------------------------------------------------------
    def build(
        self, client: Any, lateral_friction: float = 1.0, restitution: float = 0.0
    ) -> tuple[int, ...]:
        """Create the terrain in a PyBullet client; returns the static body ids (ground plane
        first when there is one). The builder is
        :func:`zmpbench.terrain.pybullet_geometry.build_terrain` (imported here, on the first
        call: this module and the description stay free of the engine)."""
        from zmpbench.terrain.pybullet_geometry import build_terrain

        lateral_friction = in_range("lateral_friction", lateral_friction, 0.0, 10.0,
                                    low_open=True, error=TerrainError)  # fmt: skip
        restitution = in_range("restitution", restitution, 0.0, 1.0, error=TerrainError)
        return build_terrain(
            self, client, lateral_friction=lateral_friction, restitution=restitution
        )

    def describe(self) -> dict[str, Any]:
        """``{"terrain": name, "terrain_params": {...}}`` for JSON summaries."""
        return {"terrain": self.name, "terrain_params": dict(self.params)}


def check_terrain(terrain: Any) -> Any:
    """``terrain`` if it is a :class:`~zmpbench.terrain.Terrain` or None, else a
    :class:`~zmpbench.terrain.TerrainError` (a name such as ``"flat"`` is not a terrain)."""
    if terrain is not None and not isinstance(terrain, Terrain):
        hint = (
            f" (e.g. zmpbench.terrain.get_terrain({terrain!r}))" if isinstance(terrain, str) else ""
        )
        raise TerrainError(
            "terrain", terrain, f"a zmpbench.terrain.Terrain{hint} or None (the flat plane)"
        )
    return terrain
