"""The named terrains of the seed paper (Sec. IV, Figs. 10-11) and one past it (``rough``).

Every terrain starts with flat ground at z = 0 under the robot's initial stance (sole centres at
x = 0) and runs along +x; it is ``WIDTH_M`` wide (y in [-0.3, 0.3] m) where it is not plain ground.
Blocks are ``BLOCK_DEPTH_M`` thick below their lowest top point, so their bottoms are buried.

Parameter limits (each raises :class:`~zmpbench.terrain.base.TerrainError` naming the limit):

* heights and lengths: a negative height, a non-positive length or count is refused, and so
  are heights above ``MAX_HEIGHT_M`` = 10 m, lengths and starts above ``MAX_LENGTH_M`` = 100 m
  and more than 100 steps, tiles or slope segments;
* treads (stairs, rough tiles): at least the sole length, ``FOOT_LENGTH_M`` = 0.098 m (HOAP-2,
  :class:`zmpbench.plan.FootShape`), since a footstep must lie entirely on one tread;
* slopes: ``MAX_SLOPE_UP_DEG`` = 18.0 deg up and ``MAX_SLOPE_DOWN_DEG`` = 19.5 deg down. These are
  the HOAP-2 model's reach on a uniform slope, found with
  :func:`zmpbench.terrain.footsteps.pair_reachable` (0.1 m footsteps, the walking crouch of
  :func:`zmpbench.sim.controller.crouch_pose`, the controller's CoM height rule, CoM phases
  0.2-0.8 of the double support, flat feet): past them a leg's reach (thigh + shank = 0.2 m) is
  exceeded, the rear leg going up (CoM at phase 0.8), the front leg going down (phase 0.2).
  These are necessary conditions only, see ``docs/terrain.md``. A test checks the numbers
  against that function, 0.5 deg either side.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from zmpbench.checks import as_float, integer, sequence
from zmpbench.terrain.base import Block, Terrain, TerrainError

#: HOAP-2 sole length [m] (the shortest tread a footstep fits on).
FOOT_LENGTH_M = 0.098
#: Steepest walkable slopes of the HOAP-2 model [deg] (module docstring).
MAX_SLOPE_UP_DEG = 18.0
MAX_SLOPE_DOWN_DEG = 19.5
#: Width of the terrain features [m] and thickness of blocks below their lowest top point [m].
WIDTH_M = 0.6
BLOCK_DEPTH_M = 0.05
#: Length of the flat plateau or landing after a feature [m].
PLATEAU_M = 1.0
#: Largest height [m], length and start [m], and count of steps, tiles or segments accepted.
MAX_HEIGHT_M = 10.0
MAX_LENGTH_M = 100.0
MAX_FEATURES = 100

STAIR_RGBA = ((0.55, 0.62, 0.72, 1.0), (0.45, 0.52, 0.64, 1.0))
SLOPE_RGBA = ((0.62, 0.70, 0.56, 1.0), (0.52, 0.62, 0.48, 1.0), (0.44, 0.55, 0.42, 1.0))


def _length(name: str, v: float) -> float:
    x = as_float(name, v, TerrainError)
    if not x > 0.0:
        raise TerrainError(name, v, "a length > 0 m")
    if x > MAX_LENGTH_M:
        raise TerrainError(name, v, f"a length <= {MAX_LENGTH_M:g} m (MAX_LENGTH_M)")
    return x


def _height(name: str, v: float) -> float:
    x = as_float(name, v, TerrainError)
    if x < 0.0:
        raise TerrainError(
            name,
            v,
            "a height >= 0 m",
            "heights are magnitudes; the terrain's name gives the direction",
        )
    if x > MAX_HEIGHT_M:
        raise TerrainError(name, v, f"a height <= {MAX_HEIGHT_M:g} m (MAX_HEIGHT_M)")
    return x


def _start(v: float) -> float:
    x = as_float("start", v, TerrainError)
    if x < 0.1:
        raise TerrainError("start", v, "a start >= 0.1 m", "the initial stance is on flat ground")
    if x > MAX_LENGTH_M:
        raise TerrainError("start", v, f"a start <= {MAX_LENGTH_M:g} m (MAX_LENGTH_M)")
    return x


def _tread(name: str, v: float) -> float:
    x = _length(name, v)
    if x < FOOT_LENGTH_M:
        raise TerrainError(
            name, v, f"a tread >= the sole length {FOOT_LENGTH_M} m",
            "a footstep must lie entirely on one tread",
        )  # fmt: skip
    return x


def _slope(name: str, v: float) -> float:
    """A signed slope angle [deg]: > 0 rises along +x."""
    a = as_float(name, v, TerrainError)
    if a > MAX_SLOPE_UP_DEG:
        raise TerrainError(
            name, v, f"an upslope <= {MAX_SLOPE_UP_DEG} deg",
            "steeper, the HOAP-2 rear leg cannot reach its foot in double support (0.2 m)",
        )  # fmt: skip
    if a < -MAX_SLOPE_DOWN_DEG:
        raise TerrainError(
            name, v, f"a downslope <= {MAX_SLOPE_DOWN_DEG} deg",
            "steeper, the HOAP-2 front leg cannot reach down in double support (0.2 m)",
        )  # fmt: skip
    return a


def _flat_block(x0: float, x1: float, top: float, bottom: float, rgba) -> Block:
    hz = (top - bottom) / 2.0
    return Block(((x0 + x1) / 2.0, 0.0, top - hz), ((x1 - x0) / 2.0, WIDTH_M / 2.0, hz), rgba=rgba)


def _slope_block(x0: float, z0: float, x1: float, z1: float, rgba) -> Block:
    """A tilted box whose top face runs from (x0, z0) to (x1, z1) over the full width."""
    theta = math.atan2(z1 - z0, x1 - x0)
    half_len = math.hypot(x1 - x0, z1 - z0) / 2.0
    hz = BLOCK_DEPTH_M / 2.0
    n = np.array([-math.sin(theta), 0.0, math.cos(theta)])  # top normal of Ry(-theta)
    top = np.array([(x0 + x1) / 2.0, 0.0, (z0 + z1) / 2.0])
    return Block(tuple(top - hz * n), (half_len, WIDTH_M / 2.0, hz), pitch=-theta, rgba=rgba)


def flat() -> Terrain:
    """Flat ground at z = 0 (an infinite plane, exactly the world of the flat-ground walks)."""
    return Terrain("flat", ground_height=0.0, params={})


def slope_transition(
    angles_deg: Sequence[float] = (5.0, 10.0, 15.0),
    lengths: Sequence[float] = (0.3, 0.3, 0.3),
    start: float = 0.3,
    plateau: float = PLATEAU_M,
    name: str = "slope_transition",
) -> Terrain:
    """Flat ground, then consecutive planar slopes, then a flat plateau (seed paper, Fig. 11).

    Args:
        angles_deg: each segment's slope [deg], > 0 rising along +x (within the limits of the
            module docstring).
        lengths: each segment's horizontal length [m].
        start: x where the first segment starts [m].
        plateau: length of the flat top (or bottom) after the last segment [m].
    """
    accepted = f"a sequence of 1 to {MAX_FEATURES} slope angles [deg]"
    angles_in = sequence("angles_deg", angles_deg, accepted, MAX_FEATURES, TerrainError)
    lengths_in = sequence("lengths", lengths, "a sequence of lengths [m]", MAX_FEATURES,
                          TerrainError)  # fmt: skip
    angles = [_slope(f"angles_deg[{i}]", a) for i, a in enumerate(angles_in)]
    lens = [_length(f"lengths[{i}]", v) for i, v in enumerate(lengths_in)]
    if len(angles) != len(lens) or not angles:
        raise TerrainError("lengths", list(lens), f"{len(angles)} lengths, one per angle (>= 1)")
    if not isinstance(name, str) or not name:
        raise TerrainError("name", name, "a non-empty name (str)")
    x0 = _start(start)
    plat = _length("plateau", plateau)
    xs, zs = [x0], [0.0]
    for a, ln in zip(angles, lens, strict=True):
        xs.append(xs[-1] + ln)
        zs.append(zs[-1] + ln * math.tan(math.radians(a)))
    z_min, z_end = min(zs), zs[-1]
    bottom = z_min - BLOCK_DEPTH_M
    # the ground plane is the lowest level; a platform carries the start above it, a plateau
    # continues the last level above it
    ground = z_min
    blocks = []
    if z_min < 0.0:
        blocks.append(_flat_block(-1.0, x0, 0.0, bottom, STAIR_RGBA[0]))
    for i in range(len(angles)):
        blocks.append(_slope_block(xs[i], zs[i], xs[i + 1], zs[i + 1], SLOPE_RGBA[i % 3]))
    if z_end > z_min:
        blocks.append(_flat_block(xs[-1], xs[-1] + plat, z_end, bottom, STAIR_RGBA[1]))
    params = {"angles_deg": angles, "lengths_m": lens, "start_m": x0, "plateau_m": plat}
    return Terrain(name, tuple(blocks), ground, params, walk_end=xs[-1] + 0.15)


def slope_up(
    angle_deg: float = 10.0, start: float = 0.3, length: float = 0.8, plateau: float = PLATEAU_M
) -> Terrain:
    """Flat ground, then a planar upslope of ``angle_deg`` [deg] from x = ``start`` over
    ``length`` [m] (horizontal), then a flat plateau."""
    a = _slope("angle_deg", angle_deg)
    if a < 0.0:
        raise TerrainError("angle_deg", angle_deg, "an angle >= 0 deg", "use slope_down to descend")
    t = slope_transition((a,), (length,), start, plateau, name="slope_up")
    return _rename_params(t, {"angle_deg": a, "start_m": t.params["start_m"], "length_m": t.params["lengths_m"][0], "plateau_m": t.params["plateau_m"]})  # fmt: skip


def slope_down(
    angle_deg: float = 10.0, start: float = 0.3, length: float = 0.8, plateau: float = PLATEAU_M
) -> Terrain:
    """Flat ground, then a planar downslope of ``angle_deg`` [deg] (a magnitude) from x =
    ``start`` over ``length`` [m] (horizontal), then flat ground at the bottom."""
    a = as_float("angle_deg", angle_deg, TerrainError)
    if a < 0.0:
        raise TerrainError(
            "angle_deg", angle_deg, "an angle >= 0 deg (a magnitude)", "use slope_up to climb"
        )
    _slope("angle_deg", -a)
    t = slope_transition((-a,), (length,), start, plateau, name="slope_down")
    return _rename_params(t, {"angle_deg": a, "start_m": t.params["start_m"], "length_m": t.params["lengths_m"][0], "plateau_m": t.params["plateau_m"]})  # fmt: skip


def _rename_params(t: Terrain, params: dict) -> Terrain:
    from dataclasses import replace

    return replace(t, params=params)


def _stairs(name: str, rise: float, tread: float, n_steps: int, start: float, landing: float, down: bool) -> Terrain:  # fmt: skip
    h = _height("height", rise)
    ln = _tread("length", tread)
    n = integer("n_steps", n_steps, 1, MAX_FEATURES, TerrainError)
    x0 = _start(start)
    land = _tread("landing", landing)
    sign = -1.0 if down else 1.0
    bottom = min(0.0, sign * n * h) - BLOCK_DEPTH_M
    blocks, treads = [], []
    if down:
        ground = -n * h
        blocks.append(_flat_block(-1.0, x0, 0.0, bottom, STAIR_RGBA[1]))
        for k in range(1, n):
            a, b = x0 + (k - 1) * ln, x0 + k * ln
            blocks.append(_flat_block(a, b, -k * h, bottom, STAIR_RGBA[k % 2]))
            treads.append((a, b))
        end = x0 + (n - 1) * ln
        treads.append((end, end + land))
    else:
        ground = 0.0
        for k in range(1, n + 1):
            a = x0 + (k - 1) * ln
            b = a + (ln if k < n else land)
            blocks.append(_flat_block(a, b, k * h, bottom, STAIR_RGBA[k % 2]))
            treads.append((a, b))
        end = x0 + (n - 1) * ln
    params = {"height_m": h, "length_m": ln, "n_steps": n, "start_m": x0, "landing_m": land}
    return Terrain(name, tuple(blocks), ground, params, tuple(treads), walk_end=end + 0.05)


def stairs_up(
    height: float = 0.03, length: float = 0.125, n_steps: int = 6, start: float = 0.3,
    landing: float = PLATEAU_M,
) -> Terrain:  # fmt: skip
    """``n_steps`` steps up, each ``height`` [m] high and ``length`` [m] long (tread), from x =
    ``start``, ending on a landing (seed paper, Fig. 10: 30 mm / 125 mm)."""
    return _stairs("stairs_up", height, length, n_steps, start, landing, down=False)


def stairs_down(
    height: float = 0.015, length: float = 0.1, n_steps: int = 6, start: float = 0.3,
    landing: float = PLATEAU_M,
) -> Terrain:  # fmt: skip
    """``n_steps`` steps down, each ``height`` [m] high, treads ``length`` [m] long, from x =
    ``start``, ending on flat ground (seed paper, Fig. 10: 15 mm / 100 mm)."""
    return _stairs("stairs_down", height, length, n_steps, start, landing, down=True)


def rough(
    max_height: float = 0.01,
    tile_length: float = 0.1,
    n_tiles: int = 8,
    start: float = 0.3,
    seed: int = 0,
) -> Terrain:
    """Seeded stepping tiles of random height, past the paper's terrains.

    ``n_tiles`` flat tiles, each ``tile_length`` [m] long and the terrain's width, follow each
    other from x = ``start``; tile ``k``'s top is at a height drawn uniformly from
    [0, ``max_height``] [m] (``numpy.random.default_rng(seed)``), so consecutive tiles differ by up
    to ``max_height`` up or down. Flat ground at z = 0 follows. Each tile is a tread: one footstep
    per tile, centred.
    """
    h = _height("max_height", max_height)
    ln = _tread("tile_length", tile_length)
    n = integer("n_tiles", n_tiles, 1, MAX_FEATURES, TerrainError)
    x0 = _start(start)
    s = integer("seed", seed, 0, None, TerrainError)
    tops = np.random.default_rng(s).uniform(0.0, h, n) if h > 0 else np.zeros(n)
    blocks, treads = [], []
    for k in range(n):
        a, b = x0 + k * ln, x0 + (k + 1) * ln
        top = float(tops[k])
        if top > 1e-6:
            blocks.append(_flat_block(a, b, top, -BLOCK_DEPTH_M, STAIR_RGBA[k % 2]))
        treads.append((a, b))
    treads.append((x0 + n * ln, x0 + n * ln + PLATEAU_M))  # the ground after the tiles
    params = {"max_height_m": h, "tile_length_m": ln, "n_tiles": n, "start_m": x0, "seed": s,
              "tile_heights_m": [round(float(t), 6) for t in tops]}  # fmt: skip
    return Terrain("rough", tuple(blocks), 0.0, params, tuple(treads), walk_end=x0 + n * ln + 0.15)
