"""Footstep placement on terrain and the HOAP-2 reach check behind the slope limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.plan import FootShape, Footstep
from zmpbench.terrain import TerrainError, get_terrain, list_terrains
from zmpbench.terrain.footsteps import (
    MAX_STEP_LENGTH_M,
    foot_on_surface,
    footstep_on,
    pair_reachable,
    plan_footsteps,
    terrain_plan,
)
from zmpbench.terrain.named import MAX_SLOPE_DOWN_DEG, MAX_SLOPE_UP_DEG

CASES = [(n, {}) for n in list_terrains()] + [
    ("slope_up", {"angle_deg": 15.0}),
    ("slope_down", {"angle_deg": 15.0}),
]
FOOT = FootShape()


@pytest.mark.parametrize(("name", "params"), CASES, ids=[f"{n}{p}" for n, p in CASES])
def test_footsteps_lie_flat_on_the_surface(name, params):
    """Every footstep's four sole corners are on the surface (1e-9 m): the foot lies flat on one
    face, its roll and pitch those of the face; x never decreases and no spacing exceeds the
    reach bound; the walk gets past the terrain's feature."""
    t = get_terrain(name, **params)
    steps = plan_footsteps(t, 10 if name == "flat" else None)
    for st in steps:
        np.testing.assert_allclose(foot_on_surface(t, st), 0.0, atol=1e-9)
        n = t.normal(*st.position[:2])
        roll, pitch = t.gradient_angles(*st.position[:2])
        assert (st.roll, st.pitch) == pytest.approx((roll, pitch), abs=1e-12)
        assert n[2] > 0.9
    x = np.array([st.position[0] for st in steps])
    assert np.all(np.diff(x) >= -1e-12)
    assert np.all(np.diff(x) <= MAX_STEP_LENGTH_M + 1e-9)
    assert x[-1] >= t.walk_end - 1e-9
    assert [s.foot for s in steps[1:]] == [s.foot for s in steps[:-1]][::-1][::-1][:0] + [
        ("left", "right")[i % 2] for i in range(len(steps) - 1)
    ]


@pytest.mark.parametrize(
    ("name", "params"),
    [("stairs_up", {}), ("stairs_down", {}), ("rough", {"seed": 2, "max_height": 0.02})],
)
def test_one_footstep_per_tread_fully_on_it(name, params):
    """On stairs and tiles each tread gets exactly one footstep (the closing step aside), centred,
    with the whole sole inside the tread."""
    t = get_terrain(name, **params)
    steps = plan_footsteps(t)[2:-1]
    short = [(a, b) for a, b in t.treads if b - a <= 2 * MAX_STEP_LENGTH_M]
    for a, b in short:
        on = [s for s in steps if a <= s.position[0] <= b]
        assert len(on) == 1, (a, b, [s.position[0] for s in on])
        x = on[0].position[0]
        assert x == pytest.approx((a + b) / 2, abs=1e-9)
        assert a <= x - FOOT.length / 2 and x + FOOT.length / 2 <= b


def test_explicit_footsteps_replace_the_planner():
    """terrain_plan takes a user's footsteps as given (the planner is replaceable)."""
    t = get_terrain("stairs_up")
    mine = [footstep_on(t, f, x, y) for f, x, y in
            [("right", 0.0, -0.039), ("left", 0.0, 0.039), ("right", 0.1, -0.039),
             ("left", 0.2375, 0.039), ("right", 0.2375, -0.039)]]  # fmt: skip
    plan = terrain_plan(t, mine)
    assert plan.footsteps == tuple(mine)
    assert plan.n_swings == 3


def _slope_pair(deg: float) -> tuple[Footstep, Footstep]:
    t = math.tan(math.radians(deg))
    p = -math.radians(deg)
    return (
        Footstep("right", (0.0, -0.039, 0.0), pitch=p),
        Footstep("left", (0.1, 0.039, 0.1 * t), pitch=p),
    )


def test_slope_limits_are_the_reach_check():
    """MAX_SLOPE_UP_DEG / MAX_SLOPE_DOWN_DEG are where pair_reachable (0.1 m footsteps on a
    uniform slope) starts failing: reachable at the limit, not 0.5 deg beyond, for the reasons
    the terrain errors give (the rear leg's reach up, the front leg's down)."""
    assert pair_reachable(*_slope_pair(MAX_SLOPE_UP_DEG)) is None
    why = pair_reachable(*_slope_pair(MAX_SLOPE_UP_DEG + 0.5))
    assert why is not None and "reach" in why and "phase 0.8" in why
    assert pair_reachable(*_slope_pair(-MAX_SLOPE_DOWN_DEG)) is None
    why = pair_reachable(*_slope_pair(-MAX_SLOPE_DOWN_DEG - 0.5))
    assert why is not None and "reach" in why and "phase 0.2" in why


def test_unreachable_stairs_raise_naming_the_pair():
    """Stairs too high for the legs are refused by the planner, naming the footsteps and limit."""
    t = get_terrain("stairs_up", height=0.06)
    with pytest.raises(
        TerrainError,
        match=r"footsteps\[\d+:\d+\].*double support the HOAP-2 legs reach.*at CoM phase",
    ):
        plan_footsteps(t)


def test_planner_parameters_checked():
    """A non-positive step length or an unknown first foot raise TerrainError."""
    t = get_terrain("flat")
    with pytest.raises(TerrainError, match="step_length"):
        plan_footsteps(t, 3, step_length=0.0)
    with pytest.raises(TerrainError, match="first_swing"):
        plan_footsteps(t, 3, first_swing="middle")


@pytest.mark.parametrize(
    ("name", "params"),
    [("stairs_up", {}), ("stairs_down", {}), ("slope_up", {"angle_deg": 10.0}),
     ("slope_down", {"angle_deg": 10.0}), ("slope_transition", {})],
)  # fmt: skip
def test_the_closing_step_is_level(name, params):
    """The walk ends with the feet side by side on one level, and the closing step starts from
    that level too (an extra step on the last face comes first when needed): no closing step
    climbs or descends."""
    steps = plan_footsteps(get_terrain(name, **params))
    a, b, c = steps[-3], steps[-2], steps[-1]
    assert c.foot == a.foot and c.position[0] == pytest.approx(b.position[0], abs=1e-12)
    for s in (a, c):
        assert s.position[2] == pytest.approx(b.position[2], abs=1e-9)
        assert (s.roll, s.pitch) == pytest.approx((b.roll, b.pitch), abs=1e-9)
