"""Terrains: the planner's surface and PyBullet's geometry are the same description."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pybullet as p
import pytest
from pybullet_utils.bullet_client import BulletClient

from zmpbench.errors import ParameterError, ZmpBenchError
from zmpbench.terrain import (
    Block,
    Terrain,
    TerrainError,
    UnknownTerrainError,
    get_terrain,
    list_terrains,
)
from zmpbench.terrain.named import FOOT_LENGTH_M, MAX_SLOPE_DOWN_DEG, MAX_SLOPE_UP_DEG
from zmpbench.terrain.pybullet_geometry import build_terrain

#: Every registered terrain with its defaults, plus the paper's slopes and a rougher field.
CASES = [(n, {}) for n in list_terrains()] + [
    ("slope_up", {"angle_deg": 15.0}),
    ("slope_down", {"angle_deg": 15.0}),
    ("rough", {"max_height": 0.03, "seed": 4}),
]


def _ray_cast(terrain: Terrain, x: np.ndarray, y: np.ndarray):
    """Vertical rays from z = 0.35 to -0.35 m (Bullet's ray-convex test is iterative: its error
    grows with the ray length, 0.8 mm on a 4 m ray, < 1e-9 m on these)."""
    c = BulletClient(connection_mode=p.DIRECT)
    try:
        ids = build_terrain(terrain, c)
        hits = c.rayTestBatch(
            [(a, b, 0.35) for a, b in zip(x, y, strict=True)],
            [(a, b, -0.35) for a, b in zip(x, y, strict=True)],
        )
    finally:
        c.disconnect()
    return ids, hits


#: Bullet's ray test against a *rotated* box (its sub-simplex convex cast) is accurate to ~1 mm
#: only (measured: up to 0.94 mm on 5 % of the points of a 15 deg face, with a 0.7 m ray); against
#: axis-aligned faces it is exact. Its contact geometry is exact: see the closest-point test.
RAY_TOL_TILTED_M = 1.5e-3


def _points(
    t: Terrain, n: int = 400, seed: int = 12, edge: float = 1e-3
) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lo, hi = t.x_extent
    x = rng.uniform(min(lo, -0.2) - 0.1, max(hi, 1.0) + 0.3, n)
    y = rng.uniform(-0.28, 0.28, n)
    keep = t.edge_distance(x, y) > edge
    assert keep.sum() > 0.75 * n
    return x[keep], y[keep]


@pytest.mark.parametrize(("name", "params"), CASES, ids=[f"{n}{p}" for n, p in CASES])
def test_height_and_normal_agree_with_ray_casts(name, params):
    """At ~400 seeded random points (> 1 mm from face edges), ``rayTestBatch`` onto the built
    PyBullet geometry hits one of its bodies with the planner's normal (1e-6) at the planner's
    height: 1e-6 m on level faces, ``RAY_TOL_TILTED_M`` on tilted ones (Bullet's ray accuracy)."""
    t = get_terrain(name, **params)
    x, y = _points(t)
    ids, hits = _ray_cast(t, x, y)
    z, n, _ = t.surface(x, y)
    hit_z = np.array([h[3][2] for h in hits])
    hit_n = np.array([h[4] for h in hits])
    assert all(h[0] in ids for h in hits)
    np.testing.assert_allclose(hit_n, n, atol=1e-6)
    level = n[:, 2] > 1.0 - 1e-12
    np.testing.assert_allclose(hit_z[level], z[level], atol=1e-6)
    np.testing.assert_allclose(hit_z[~level], z[~level], atol=RAY_TOL_TILTED_M)


@pytest.mark.parametrize(("name", "params"), CASES, ids=[f"{n}{p}" for n, p in CASES])
def test_contact_geometry_is_the_planner_surface(name, params):
    """A 1 mm sphere put 4 mm above the planner's surface along its normal is 3 mm from the
    built geometry (``getClosestPoints``, the contact algorithm), to 1e-9 m, with the planner's
    normal: the robot's pads touch exactly the surface the planner describes. (Points > 10 mm
    from face edges, so the sphere is not nearer a neighbouring face at a crease.)"""
    t = get_terrain(name, **params)
    x, y = _points(t, 150, seed=5, edge=0.01)
    z, n, _ = t.surface(x, y)
    c = BulletClient(connection_mode=p.DIRECT)
    try:
        ids = t.build(c)
        ball = c.createMultiBody(0.0, c.createCollisionShape(p.GEOM_SPHERE, radius=0.001))
        for k in range(x.size):
            centre = np.array([x[k], y[k], z[k]]) + 0.004 * n[k]
            c.resetBasePositionAndOrientation(ball, centre.tolist(), (0, 0, 0, 1))
            pts = [q for body in ids for q in c.getClosestPoints(ball, body, 0.02)]
            best = min(pts, key=lambda q: q[8])
            assert best[8] == pytest.approx(0.003, abs=1e-9)
            np.testing.assert_allclose(best[7], n[k], atol=1e-9)  # normal on B, towards A
    finally:
        c.disconnect()


def test_slope_normals_are_the_slope():
    """A slope_up of a degrees has the normal (-sin a, 0, cos a) on its face and height x tan a."""
    t = get_terrain("slope_up", angle_deg=12.0, start=0.3)
    a = math.radians(12.0)
    np.testing.assert_allclose(t.normal(0.6, 0.1), (-math.sin(a), 0.0, math.cos(a)), atol=1e-12)
    assert t.height(0.6, 0.1) == pytest.approx(0.3 * math.tan(a), abs=1e-12)
    roll, pitch = t.gradient_angles(0.6, 0.1)
    assert (roll, pitch) == pytest.approx((0.0, -a), abs=1e-12)


def test_stairs_heights_follow_the_parameters():
    """Stairs: tread k (1-based) is k * height up (down), from start + (k - 1) * length."""
    up = get_terrain("stairs_up", height=0.03, length=0.125, n_steps=4, start=0.3)
    xs = 0.3 + 0.125 * (np.arange(4) + 0.5)
    np.testing.assert_allclose(up.height(xs, 0.0), 0.03 * (np.arange(4) + 1), atol=1e-12)
    down = get_terrain("stairs_down", height=0.015, length=0.1, n_steps=4, start=0.3)
    xs = 0.3 + 0.1 * (np.arange(4) + 0.5)
    np.testing.assert_allclose(down.height(xs, 0.0), -0.015 * (np.arange(4) + 1), atol=1e-12)
    assert down.height(-0.5, 0.0) == 0.0 and up.height(0.0, 0.0) == 0.0


def test_rough_is_seeded():
    """The same seed gives the same tiles; another seed other tiles; heights within the bound."""
    a, b = get_terrain("rough", seed=3), get_terrain("rough", seed=3)
    c = get_terrain("rough", seed=4)
    assert a.params["tile_heights_m"] == b.params["tile_heights_m"]
    assert a.params["tile_heights_m"] != c.params["tile_heights_m"]
    h = np.array(a.params["tile_heights_m"])
    assert np.all((h >= 0.0) & (h <= a.params["max_height_m"]))


def test_unknown_terrain_lists_the_known_ones():
    """An unknown name raises UnknownTerrainError (a KeyError) naming every registered terrain."""
    with pytest.raises(UnknownTerrainError) as info:
        get_terrain("moon")
    assert isinstance(info.value, KeyError) and isinstance(info.value, ZmpBenchError)
    for name in list_terrains():
        assert name in str(info.value)
    with pytest.raises(TerrainError, match="stairs_up parameter = 'angle_deg'"):
        get_terrain("stairs_up", angle_deg=3.0)


@pytest.mark.parametrize(
    ("name", "params", "pattern"),
    [
        ("stairs_up", {"height": -0.01}, r"height = -0\.01 .*a height >= 0 m"),
        ("stairs_down", {"height": -0.002}, r"height = -0\.002 .*a height >= 0 m"),
        ("rough", {"max_height": -0.01}, r"max_height = -0\.01 .*a height >= 0 m"),
        (
            "stairs_up",
            {"length": 0.09},
            rf"length = 0\.09 .*tread >= the sole length {FOOT_LENGTH_M} m",
        ),
        ("stairs_down", {"length": 0.097}, r"length = 0\.097 .*0\.098 m"),
        ("rough", {"tile_length": 0.05}, r"tile_length = 0\.05 .*0\.098 m"),
        (
            "slope_up",
            {"angle_deg": 25.0},
            rf"angle_deg = 25\.0 .*upslope <= {MAX_SLOPE_UP_DEG} deg.*rear leg cannot reach",
        ),
        (
            "slope_down",
            {"angle_deg": 30.0},
            rf"angle_deg = -30\.0 .*downslope <= {MAX_SLOPE_DOWN_DEG} deg.*reach",
        ),
        (
            "slope_transition",
            {"angles_deg": (5, 10, 21)},
            rf"angles_deg\[2\] = 21 .*upslope <= {MAX_SLOPE_UP_DEG}",
        ),
        ("slope_up", {"angle_deg": -5.0}, r"angle_deg = -5\.0 .*>= 0 deg.*slope_down"),
        ("stairs_up", {"n_steps": 0}, r"n_steps = 0"),
        ("slope_up", {"start": 0.0}, r"start = 0\.0 .*>= 0\.1 m"),
    ],
)
def test_bad_parameters_raise_naming_the_limit(name, params, pattern):
    """Negative heights, short treads, unreachable slopes... raise TerrainError with the limit."""
    with pytest.raises(TerrainError, match=pattern) as info:
        get_terrain(name, **params)
    assert isinstance(info.value, ParameterError)


def test_block_checks_its_fields():
    """A block with a zero size or a top face turned sideways is refused."""
    with pytest.raises(TerrainError, match=r"block.half_extents\[1\]"):
        Block((0, 0, 0), (0.1, 0.0, 0.1))
    with pytest.raises(TerrainError, match="block.pitch"):
        Block((0, 0, 0), (0.1, 0.1, 0.1), pitch=2.0)


NO_PYBULLET = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("pybullet", "pybullet_utils"):
            raise ImportError(f"{name} is blocked by the test")
sys.meta_path.insert(0, Block())
import zmpbench.terrain as T
import analysis.runs
for name in T.list_terrains():
    t = T.get_terrain(name)
    assert t.height(0.0, 0.0) == 0.0 and t.describe()["terrain"] == name
assert analysis.runs.known_terrains() == T.list_terrains()
try:
    import zmpbench.terrain.pybullet_geometry
except ImportError:
    pass
else:
    raise AssertionError("pybullet was not blocked")
assert not any(m.split(".")[0] == "pybullet" for m in sys.modules)
print("ok")
"""


def test_terrain_descriptions_import_no_physics_engine():
    """``import zmpbench.terrain`` (and the runs' terrain list) works with PyBullet unimportable:
    only :mod:`zmpbench.terrain.pybullet_geometry` needs it."""
    res = subprocess.run(
        [sys.executable, "-c", NO_PYBULLET], capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 0 and res.stdout.strip() == "ok", res.stderr


def test_build_and_the_builder_make_the_same_bodies():
    """:meth:`Terrain.build` is :func:`build_terrain`: the same bodies, friction set on each."""
    t = get_terrain("stairs_up")
    shapes = []
    for build in (lambda c: t.build(c, lateral_friction=0.7), lambda c: build_terrain(t, c, 0.7)):
        c = BulletClient(connection_mode=p.DIRECT)
        try:
            ids = build(c)
            shapes.append(
                [(c.getCollisionShapeData(b, -1), c.getDynamicsInfo(b, -1)[1]) for b in ids]
            )
        finally:
            c.disconnect()
    assert shapes[0] == shapes[1] and len(shapes[0]) == 2
    assert all(friction == pytest.approx(0.7) for _, friction in shapes[0])
