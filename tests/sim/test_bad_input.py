"""Bad input to the walk settings, ``simulate_walk`` and the PyBullet world (issue 10, part A).

Nothing here walks: every refusal comes before the plan is generated, and the PyBullet-bound
tests at most open a child process (the display check) or construct one world. Each test draws
bad values of one class and asserts the typed error naming the parameter, within the time limit
(:mod:`tests.badinput`).
"""

from __future__ import annotations

import math
import sys
import typing

import numpy as np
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
    refused,
)
from zmpbench import FootstepPlan
from zmpbench.errors import DisplayError, ParameterError
from zmpbench.sim import display, simulate_walk
from zmpbench.sim.settings import (
    MAX_PHYSICS_STEPS,
    MAX_PUSHES,
    MAX_SIMULATED_TIME_S,
    FallCriteria,
    Push,
    WalkSettings,
)
from zmpbench.terrain import TerrainError

linux_only = pytest.mark.skipif(sys.platform != "linux", reason="X display semantics")


def short_plan() -> FootstepPlan:
    return FootstepPlan.straight_walk(1, 0.05, 0.078, 0.6, 0.1, initial_rest=0.2, final_rest=0.2)


def walk(**kw):
    return lambda: simulate_walk(short_plan(), "convolution_sum", **kw)


# -- WalkSettings: every setting, by its type ----------------------------------------------------
TYPES = WalkSettings.types()
NUMERIC = sorted(
    p
    for p, tp in TYPES.items()
    if typing.get_origin(tp) is not tuple and {float, int} & set(typing.get_args(tp) or {tp})
)  # swing.window and disturbances.pushes: in the table of the issue's examples
CHOICES = sorted(p for p, tp in TYPES.items() if tp is str)
FLAGS = sorted(p for p, tp in TYPES.items() if tp is bool)


def _bad_numbers(path: str) -> st.SearchStrategy:
    tp = TYPES[path]
    args = set(typing.get_args(tp)) or {tp}
    junk = [non_finite, st.text(max_size=3), st.just("0.02"), st.booleans(), huge,
            st.lists(st.floats(0, 0.01), min_size=1, max_size=2), st.just({"v": 1})]  # fmt: skip
    if type(None) not in args:
        junk.append(st.none())
    if int in args and float not in args:
        junk += [st.floats(0.5, 0.5), st.integers(10**19, 10**30), st.integers(-(10**6), -1)]
    return st.one_of(*junk)


@pytest.mark.parametrize("path", NUMERIC)
@FEW
@given(data=st.data())
def test_every_numeric_setting_refuses_bad_values(path, data):
    value = data.draw(_bad_numbers(path))
    refused(lambda: WalkSettings().replace({path: value}), path, ParameterError)


@pytest.mark.parametrize(
    ("path", "value"),
    [
        ("contact.solver_iterations", 0),  # issue 10: an all-NaN ZMP
        ("contact.lateral_friction", math.nan),  # issue 10: NaN friction accepted
        ("timing.settle_time", 1e300),  # issue 10: hung
        ("swing.height", "0.02"),  # text taken for a number
        ("swing.height", True),  # a bool taken for 1 m
        ("swing.window", "00"),  # text taken for two shares (0, 0)
        ("swing.window", (False, False)),
        ("swing.window", (0.1, 0.2, 0.3)),
        ("disturbances.seed", "a"),  # issue 10: bad seed
        ("disturbances.seed", -1),
        ("disturbances.pushes", 3),  # issue 10: bad pushes
        ("disturbances.pushes", [1]),
        ("disturbances.pushes", [{"start": "a", "duration": 1.0, "force": (0, 0, 0)}]),
        ("disturbances.pushes", [{"start": 0.0, "duration": 1.0, "force": "abc"}]),
        ("disturbances.pushes", [{"start": 0.0}]),
        ("fall", 3),  # issue 10: bad fall
        ("fall", "x"),
        ("fall", {"max_tilt_deg": "x"}),
        ("fall", {"nope": 1.0}),
        ("timing", [1]),
        ("robot", ["hoap2"]),
        ("robot", ""),
    ],
)
def test_the_issue_examples_of_bad_settings(path, value):
    head = path.split(".")[0]
    refused(lambda: WalkSettings().replace({path: value}), head, ParameterError)


@pytest.mark.parametrize("path", CHOICES)
@SETTINGS
@given(value=st.one_of(not_a_name.filter(lambda v: not isinstance(v, str)), st.just("")))
def test_every_named_setting_refuses_what_is_not_a_name(path, value):
    refused(lambda: WalkSettings().replace({path: value}), path, ParameterError)


@pytest.mark.parametrize("path", FLAGS)
@SETTINGS
@given(value=not_a_bool)
def test_every_flag_refuses_what_is_not_a_bool(path, value):
    refused(lambda: WalkSettings().replace({path: value}), path, ParameterError)


@SETTINGS
@given(key=st.one_of(st.integers(), st.none(), st.tuples(st.text(max_size=2))))
def test_setting_names_must_be_names(key):
    refused(lambda: WalkSettings().replace({key: 1.0}), "setting", ParameterError)


@SETTINGS
@given(data=st.one_of(st.lists(st.integers(), max_size=2), st.integers(), st.text(max_size=3)))
def test_from_dict_refuses_what_is_not_a_mapping(data):
    refused(lambda: WalkSettings.from_dict(data), "settings", ParameterError)


@SETTINGS
@given(
    name=st.sampled_from(["start", "duration", "force"]),
    value=st.one_of(bad_number, huge, st.just((1e5, 0.0, 0.0))),
)
def test_push_refuses_bad_fields(name, value):
    kw = {"start": 0.5, "duration": 0.1, "force": (5.0, 0.0, 0.0), name: value}
    refused(lambda: Push(**kw), f"push.{name}", ParameterError)


@SETTINGS
@given(n=st.integers(MAX_PUSHES + 1, 10**7))
@example(n=10**6)  # hung: a million pushes were each validated
def test_the_pushes_are_capped_before_they_are_read(n):
    class Many(list):  # a sequence whose items are never reached
        def __len__(self):
            return n

    exc = refused(lambda: WalkSettings().replace(pushes=Many()), "pushes", ParameterError,
                  seconds=2.0, max_alloc_mb=1.0)  # fmt: skip
    assert str(MAX_PUSHES) in str(exc)


@SETTINGS
@given(
    physics_dt=st.sampled_from([1e-5, 2e-5, 1e-4, 2.5e-4, 5e-4]),
    max_time=st.floats(2001.0, MAX_SIMULATED_TIME_S),
)
def test_max_time_is_capped_in_physics_steps(physics_dt, max_time):
    change = {"timing.physics_dt": physics_dt, "timing.ik_dt": 1e-3, "timing.max_time": max_time}
    refused(
        lambda: WalkSettings().replace(change),
        "timing.max_time",
        ParameterError,
    )


# -- simulate_walk: refused before anything is planned -------------------------------------------
@SETTINGS
@given(terrain=st.one_of(st.sampled_from(["flat", "stairs_up"]), st.integers(), st.just({})))
@example(terrain="flat")  # issue 10: a name where a Terrain is expected
def test_simulate_walk_refuses_a_terrain_that_is_not_one(terrain):
    refused(walk(terrain=terrain), "terrain", TerrainError)


@SETTINGS
@given(robot=st.one_of(st.just("hoap2"), st.integers(), st.just(object())))
def test_simulate_walk_refuses_a_robot_that_is_not_one(robot):
    refused(walk(robot=robot), "robot", ParameterError)


@SETTINGS
@given(fall=st.one_of(st.integers(), st.text(max_size=3), st.just({"max_tilt_deg": math.nan})))
def test_simulate_walk_refuses_bad_fall_criteria(fall):
    refused(walk(fall=fall), "fall", ParameterError)


@SETTINGS
@given(pushes=st.one_of(st.integers(), st.just([{"force": "abc"}]), st.just([object()])))
def test_simulate_walk_refuses_bad_pushes(pushes):
    refused(walk(pushes=pushes), "pushes", ParameterError)


@SETTINGS
@given(settings=st.one_of(st.integers(), st.just({"timing": {}}), st.text(max_size=3)))
def test_simulate_walk_refuses_settings_that_are_not_settings(settings):
    refused(walk(settings=settings), "settings", ParameterError)


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"generator_params": [1, 2]}, "generator_params"),
        ({"generator_params": {1: 2}}, "generator_params"),
        ({"generator_params": {"nope": 1}}, "nope"),
        ({"controller_options": [1]}, "controller_options"),
        ({"controller_options": {"swing_height": "x"}}, "swing_height"),
        ({"on_step": 3}, "on_step"),
        ({"gui": "yes"}, "gui"),
        ({"gui": 1}, "gui"),
        ({"initial_pose": {"nope": 0.1}}, "initial_pose"),
        ({"initial_pose": {"rleg_hip_pitch": math.nan}}, "initial_pose"),
        ({"initial_pose": [0.1]}, "initial_pose"),
        ({"settle_time": 1e300}, "settle_time"),  # issue 10: hung
        ({"nope": 1}, "nope"),
    ],
)
def test_simulate_walk_refuses_bad_arguments(kw, name):
    refused(walk(**kw), name, ParameterError, seconds=10.0)


@SETTINGS
@given(name=not_a_name)
@example(name=["convolution_sum"])
def test_simulate_walk_refuses_a_generator_that_is_not_a_name(name):
    refused(lambda: simulate_walk(short_plan(), name), "generator", ParameterError)


@SETTINGS
@given(plan=st.one_of(st.none(), st.integers(), st.just({})))
def test_simulate_walk_refuses_what_is_not_a_plan(plan):
    refused(lambda: simulate_walk(plan, "convolution_sum"), "plan", ParameterError)


@FEW
@given(n=st.integers(2400, 9000))
def test_a_plan_past_the_simulated_time_cap_is_refused_before_planning(n):
    long = FootstepPlan.straight_walk(n, 0.1, 0.078, 1.5)  # > 3600 s
    exc = refused(lambda: simulate_walk(long, "convolution_sum"), "plan.duration",
                  ParameterError, seconds=5.0)  # fmt: skip
    assert f"{MAX_SIMULATED_TIME_S:g}" in str(exc)


def test_a_plan_past_the_physics_step_cap_is_refused_before_planning():
    plan = FootstepPlan.straight_walk(300, 0.1, 0.078, 1.5)  # 453.7 s: 4.5e7 steps at 1e-5 s
    s = WalkSettings().replace({"timing.physics_dt": 1e-5, "timing.ik_dt": 1e-3})
    exc = refused(lambda: simulate_walk(plan, "convolution_sum", settings=s), "plan.duration",
                  ParameterError, seconds=5.0, max_alloc_mb=20.0)  # fmt: skip
    assert f"{MAX_PHYSICS_STEPS:,}" in str(exc)


def test_the_simulated_time_cap_allows_the_benchmark_walk():
    from zmpbench.sim.controller import check_walk_size

    check_walk_size(FootstepPlan.straight_walk(1000, 0.1, 0.078, 1.5, 0.2), WalkSettings())


def test_an_unknown_stabilizer_is_refused_before_planning():
    s = WalkSettings().replace({"feedback.stabilizer": "nope"})
    refused(walk(settings=s), "stabilizer", Exception, seconds=5.0)


# -- gui=True without a usable display -----------------------------------------------------------
@pytest.fixture
def no_cache(monkeypatch):
    monkeypatch.setattr(display, "_working", set())


@linux_only
@pytest.mark.parametrize("where", ["unset", ":4321"])
def test_gui_without_a_usable_display_is_a_typed_error(monkeypatch, no_cache, where):
    """Issue 10: a PyBullet GUI connection without a display ended the interpreter. The child
    process dies instead; this test (and its interpreter) lives on."""
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if where == "unset":
        monkeypatch.delenv("DISPLAY", raising=False)
    else:
        monkeypatch.setenv("DISPLAY", where)  # set, but nothing listens there
    exc = refused(display.require_gui, "gui", DisplayError, seconds=40.0)
    assert "DISPLAY" in str(exc)
    refused(walk(gui=True), "gui", DisplayError, seconds=40.0)


@linux_only
def test_a_world_with_gui_is_refused_before_it_connects(monkeypatch, no_cache):
    from zmpbench.robots import get_robot
    from zmpbench.sim.pybullet_world import PyBulletWorld

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    refused(lambda: PyBulletWorld(get_robot("hoap2"), gui=True), "gui", DisplayError, seconds=40.0)


def test_a_display_that_works_is_checked_once(monkeypatch, no_cache):
    calls = []
    real = display.subprocess.run

    def run(*args, **kw):
        calls.append(args)
        return real([sys.executable, "-c", "pass"], **{k: v for k, v in kw.items()})

    monkeypatch.setattr(display.subprocess, "run", run)
    display.require_gui()
    display.require_gui()
    assert len(calls) == 1


def test_a_display_check_that_hangs_is_a_typed_error(monkeypatch, no_cache):
    monkeypatch.setattr(display, "GUI_PROBE", "import time; time.sleep(30)")
    monkeypatch.setattr(display, "GUI_PROBE_TIMEOUT_S", 0.5)
    exc = refused(display.require_gui, "gui", DisplayError, seconds=10.0)
    assert "within 0.5 s" in str(exc)


# -- the PyBullet world: refused before the engine is touched ------------------------------------
@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"terrain": "flat"}, "terrain"),
        ({"timestep": math.nan}, "timestep"),
        ({"position_gain": "0.5"}, "position_gain"),
        ({"velocity_gain": -1.0}, "velocity_gain"),
        ({"lateral_friction": math.nan}, "lateral_friction"),
        ({"solver_iterations": 0}, "solver_iterations"),  # issue 10: an all-NaN ZMP
        ({"solver_iterations": 2.5}, "solver_iterations"),
        ({"gui": "no"}, "gui"),
    ],
)
def test_the_world_refuses_bad_arguments(kw, name):
    from zmpbench.robots import get_robot
    from zmpbench.sim.pybullet_world import PyBulletWorld

    refused(lambda: PyBulletWorld(get_robot("hoap2"), **kw), name, ParameterError)


def test_the_world_refuses_what_is_not_a_robot():
    from zmpbench.sim.pybullet_world import PyBulletWorld

    refused(lambda: PyBulletWorld("hoap2"), "robot", ParameterError)


def test_a_valid_world_still_builds():
    from zmpbench.robots import get_robot
    from zmpbench.sim.pybullet_world import PyBulletWorld
    from zmpbench.terrain import get_terrain

    with PyBulletWorld(get_robot("hoap2"), terrain=get_terrain("stairs_up")) as world:
        assert len(world.joint_names) == 25
        assert np.isfinite(world.read().com).all()


def test_fall_criteria_refuse_bad_values():
    refused(lambda: FallCriteria(max_tilt_deg=math.inf), "fall.max_tilt_deg", ParameterError)
    refused(lambda: FallCriteria(foot_contacts_only=1), "fall.foot_contacts_only", ParameterError)
