"""Bad input to terrains, blocks, the named terrains and the footstep planner (issue 10, part A).

Each test draws bad values of one class and asserts a :class:`TerrainError` naming the parameter,
within the time limit (:mod:`tests.badinput`); no PyBullet is needed except for ``build``.
"""

from __future__ import annotations

import inspect
import math

import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from tests.badinput import (
    FEW,
    SETTINGS,
    bad_number,
    huge,
    non_finite,
    not_a_bool,
    not_a_name,
    not_a_number_sequence,
    refused,
)
from zmpbench.checks import MAX_COORDINATE_M
from zmpbench.errors import ZmpBenchError
from zmpbench.plan import Footstep
from zmpbench.terrain import TERRAINS, Block, Terrain, TerrainError, get_terrain, named
from zmpbench.terrain.footsteps import (
    MAX_TERRAIN_STEPS,
    footstep_on,
    pair_reachable,
    plan_footsteps,
    terrain_plan,
)

BLOCK = {"center": (0.5, 0.0, 0.0), "half_extents": (0.1, 0.3, 0.05)}
bad_rgba = st.one_of(
    not_a_number_sequence,
    st.just("red"),
    st.just((2.0, 0.0, 0.0, 1.0)),
    st.just((0.1, 0.2, 0.3)),
    st.lists(st.floats(-1e9, -0.01), min_size=4, max_size=4),
)


# -- Block ---------------------------------------------------------------------------------------
@SETTINGS
@given(
    name=st.sampled_from(["center", "half_extents"]),
    value=st.one_of(not_a_number_sequence, st.lists(huge, min_size=3, max_size=3), st.just("abc")),
)
@example(name="center", value=(1e300, 0.0, 0.0))  # accepted before
def test_block_refuses_bad_vectors(name, value):
    refused(lambda: Block(**{**BLOCK, name: value}), f"block.{name}", TerrainError)


@SETTINGS
@given(name=st.sampled_from(["roll", "pitch", "yaw"]), value=bad_number)
@example(name="yaw", value=math.nan)  # issue 10: yaw unchecked
@example(name="roll", value="a")  # a raw ValueError before
def test_block_refuses_bad_angles(name, value):
    refused(lambda: Block(**BLOCK, **{name: value}), f"block.{name}", TerrainError)


@SETTINGS
@given(value=bad_rgba)
def test_block_refuses_bad_colours(value):  # issue 10: rgba unchecked
    refused(lambda: Block(**BLOCK, rgba=value), "block.rgba", TerrainError)


# -- Terrain -------------------------------------------------------------------------------------
@SETTINGS
@given(value=st.one_of(bad_number, huge))
@example(value=math.nan)  # issue 10: answered NaN heights
@example(value="a")  # a raw ValueError before
@example(value=[1])  # a raw TypeError before
def test_terrain_refuses_bad_ground_heights(value):
    refused(lambda: Terrain("t", ground_height=value), "ground_height", TerrainError)


@SETTINGS
@given(
    value=st.one_of(
        st.just((1, 2)),  # not pairs: a raw "cannot unpack" before
        st.just(((1.0, 0.0),)),  # reversed
        st.just(((0.0, math.nan),)),  # issue 10: NaN treads accepted
        st.just(((0.0, 1e300),)),
        st.just("ab"),
        st.just(3),
        st.lists(st.tuples(st.text(max_size=2), st.floats()), min_size=1, max_size=2),
    )
)
def test_terrain_refuses_bad_treads(value):
    refused(lambda: Terrain("t", treads=value), "treads", TerrainError)


@SETTINGS
@given(value=st.one_of(bad_number, huge))
def test_terrain_refuses_bad_walk_ends(value):
    refused(lambda: Terrain("t", walk_end=value), "walk_end", TerrainError)


@SETTINGS
@given(value=bad_rgba)
def test_terrain_refuses_bad_ground_colours(value):
    refused(lambda: Terrain("t", ground_rgba=value), "ground_rgba", TerrainError)


@SETTINGS
@given(value=st.one_of(not_a_name.filter(lambda v: not isinstance(v, str)), st.just("")))
def test_terrain_refuses_names_that_are_not_names(value):
    refused(lambda: Terrain(value), "name", TerrainError)


@SETTINGS
@given(value=st.one_of(st.integers(), st.text(max_size=3), st.lists(st.integers(), max_size=2)))
def test_terrain_refuses_params_that_are_not_a_mapping(value):
    refused(lambda: Terrain("t", params=value), "params", TerrainError)


@SETTINGS
@given(value=st.one_of(st.integers(), st.none(), st.just("b"), st.lists(st.integers(), min_size=1)))
def test_terrain_refuses_blocks_that_are_not_blocks(value):
    refused(lambda: Terrain("t", blocks=value), "blocks", TerrainError)


@SETTINGS
@given(
    value=st.one_of(
        st.text(min_size=1, max_size=3), st.none(), st.just({"x": 1}), st.just(object())
    )
)
def test_surface_queries_refuse_what_is_not_a_coordinate(value):
    t = named.flat()
    refused(lambda: t.height(value, 0.0), "x", TerrainError)
    refused(lambda: t.surface(0.0, value), "y", TerrainError)


@SETTINGS
@given(x=non_finite)
def test_a_non_finite_query_point_has_no_surface(x):
    t = named.stairs_up()
    assert math.isnan(t.height(x, 0.0))  # not the ground plane's height
    refused(lambda: t.gradient_angles(x, 0.0), "(x, y)", TerrainError)


@SETTINGS
@given(yaw=bad_number)
def test_gradient_angles_refuse_a_bad_yaw(yaw):
    refused(lambda: named.flat().gradient_angles(0.0, 0.0, yaw), "yaw", TerrainError)


@SETTINGS
@given(
    name=st.sampled_from(["lateral_friction", "restitution"]),
    value=st.one_of(bad_number, huge, st.just(-0.5)),
)
def test_build_refuses_bad_contact_numbers_before_touching_the_engine(name, value):
    client = object()  # never reached: the numbers are checked first
    refused(lambda: named.flat().build(client, **{name: value}), name, TerrainError)


# -- the named terrains --------------------------------------------------------------------------
NUMERIC = [
    (terrain, p.name)
    for terrain, factory in sorted(TERRAINS.items())
    for p in inspect.signature(factory).parameters.values()
    if isinstance(p.default, (int, float)) and not isinstance(p.default, bool)
]


@pytest.mark.parametrize(("terrain", "name"), NUMERIC, ids=[f"{t}.{n}" for t, n in NUMERIC])
@SETTINGS
@given(value=st.one_of(bad_number, huge, st.just(-1), st.integers(10**6, 10**12)))
@example(value=True)  # issue 10: a bool height was 1 m
@example(value=1e300)  # accepted: a 1e300 m stair
def test_named_terrain_numbers_refuse_bad_values(terrain, name, value):
    if name == "seed" and isinstance(value, int) and not isinstance(value, bool) and value >= 0:
        value = -value - 1  # every integer >= 0 seeds
    refused(lambda: get_terrain(terrain, **{name: value}), name, TerrainError)


@SETTINGS
@given(
    name=st.sampled_from(["angles_deg", "lengths"]),
    value=st.one_of(
        not_a_number_sequence, st.lists(st.floats(0.1, 1.0), min_size=101, max_size=101)
    ),
)
@example(name="angles_deg", value=5)  # issue 10: "'int' object is not iterable"
@example(name="angles_deg", value=None)
def test_slope_transition_refuses_bad_sequences(name, value):
    kw = {name: value}
    if isinstance(value, list) and len(value) == 101 and name == "lengths":
        kw["angles_deg"] = [5.0] * 100  # valid, so that the 101 lengths are what is refused
    refused(lambda: get_terrain("slope_transition", **kw), name, TerrainError)


@SETTINGS
@given(name=not_a_name)
@example(name=["flat"])  # a list where a name is expected
def test_get_terrain_refuses_names_that_are_not_names(name):
    refused(lambda: get_terrain(name), "terrain", ZmpBenchError)


@SETTINGS
@given(key=st.text(min_size=1, max_size=5).filter(lambda k: k not in {"height", "length"}))
def test_get_terrain_refuses_unknown_parameters(key):
    refused(lambda: get_terrain("stairs_up", **{key: 1.0}), "stairs_up", TerrainError)


# -- the footstep planner ------------------------------------------------------------------------
@SETTINGS
@given(
    name=st.sampled_from(["step_length", "max_step_length", "step_width", "edge_margin"]),
    value=st.one_of(bad_number, huge, st.floats(1.01, 1e6)),
)
@example(name="step_length", value=1e300)  # looped forever before (1e300 - 0.001 == 1e300)
def test_plan_footsteps_refuses_bad_spacings(name, value):
    refused(lambda: plan_footsteps(named.flat(), **{name: value}), name, TerrainError, seconds=5.0)


OPTIONS = {
    "first_swing": not_a_name,
    "foot_shape": st.one_of(st.text(max_size=3), st.integers(), st.just(object())),
    "check_reach": not_a_bool,
    "n_steps": st.one_of(
        st.integers(MAX_TERRAIN_STEPS + 1, 10**12),
        st.integers(-5, 0),
        st.floats(),
        st.text(max_size=2),
        st.booleans(),
    ),  # fmt: skip
}


@pytest.mark.parametrize("name", sorted(OPTIONS))
@SETTINGS
@given(data=st.data())
def test_plan_footsteps_refuses_bad_options(name, data):
    value = data.draw(OPTIONS[name])
    refused(lambda: plan_footsteps(named.flat(), **{name: value}), name, TerrainError, seconds=5.0)


@SETTINGS
@given(value=st.one_of(st.text(max_size=4), st.none(), st.integers(), st.just({"x": 1})))
@example(value="flat")
def test_the_planner_refuses_what_is_not_a_terrain(value):
    refused(lambda: plan_footsteps(value), "terrain", TerrainError)
    refused(lambda: terrain_plan(value), "terrain", TerrainError)


@FEW  # each example plans 1000 footsteps before the cap
@given(walk_end=st.floats(200.0, MAX_COORDINATE_M))
def test_a_walk_end_out_of_reach_is_capped(walk_end):
    exc = refused(lambda: plan_footsteps(Terrain("far", walk_end=walk_end), check_reach=False),
                  "walk_end", TerrainError, seconds=10.0)  # fmt: skip
    assert str(MAX_TERRAIN_STEPS) in str(exc)


@SETTINGS
@given(key=st.text(min_size=1, max_size=6).filter(lambda k: k.isidentifier()))
def test_terrain_plan_refuses_unknown_options(key):
    if key in {"step_length", "max_step_length", "step_width", "first_swing", "foot_shape",
               "edge_margin", "check_reach"}:  # fmt: skip
        return
    refused(lambda: terrain_plan(named.flat(), **{key: 1}), "terrain_plan option", TerrainError)


@SETTINGS
@given(
    value=st.one_of(
        st.integers(), st.text(max_size=2), st.lists(st.integers(), min_size=3, max_size=3)
    )
)
def test_terrain_plan_refuses_footsteps_that_are_not_footsteps(value):
    refused(lambda: terrain_plan(named.flat(), value), "footsteps", TerrainError)


@SETTINGS
@given(name=st.sampled_from(["x", "y", "yaw"]), value=bad_number)
def test_footstep_on_refuses_bad_numbers(name, value):
    kw = {"x": 0.1, "y": 0.0, "yaw": 0.0, name: value}
    refused(lambda: footstep_on(named.flat(), "left", **kw), name, TerrainError)


REACH = {
    "rise_fraction": st.one_of(bad_number.filter(lambda v: v is not None), st.floats(1.01, 1e9)),
    "phases": st.one_of(
        not_a_number_sequence, st.lists(st.floats(1.01, 10.0), min_size=1, max_size=3)
    ),
    "robot": st.one_of(st.just("hoap2"), st.integers(), st.just(object())),
    "rear": st.one_of(st.none(), st.just((0.0, 0.0, 0.0)), st.just("left")),
}


@pytest.mark.parametrize("name", sorted(REACH))
@SETTINGS
@given(data=st.data())
def test_pair_reachable_refuses_bad_arguments(name, data):
    kw = {
        "rear": Footstep("right", (0.0, -0.039, 0.0)),
        "front": Footstep("left", (0.1, 0.039, 0.0)),
        name: data.draw(REACH[name]),
    }
    refused(lambda: pair_reachable(**kw), name, TerrainError)
