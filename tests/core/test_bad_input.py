"""Bad input to the core's entry points (issue 10, part A): plan constructors, ``zmp_reference``,
``ZmpReference.from_samples``, ``LIPM``, the registry and every registered generator.

Each test draws bad values of one class (non-finite, wrong type, out of range, past a cap) and
asserts the typed error naming the parameter, within the time limit (:mod:`tests.badinput`).
The examples the issue lists are pinned with ``@example``.
"""

from __future__ import annotations

import dataclasses
import math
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
    not_a_number_sequence,
    refused,
    typed_or_finite,
)
from zmpbench import (
    LIPM,
    FootShape,
    Footstep,
    FootstepPlan,
    ZmpReference,
    dsp_duration,
    generator_class,
    get_generator,
    list_generators,
    max_zmp_speed,
    zmp_reference,
)
from zmpbench.checks import MAX_COORDINATE_M, MAX_PLAN_DURATION_S, MAX_SAMPLES, MAX_SWINGS
from zmpbench.errors import (
    JerkBoundError,
    ParameterError,
    PlanError,
    SolverError,
    ValidationError,
    ZmpBenchError,
)
from zmpbench.lipm import derivatives_from_positions

GOOD = {"n_steps": 3, "step_length": 0.1, "step_width": 0.078, "step_duration": 1.0}


def plan() -> FootstepPlan:
    return FootstepPlan.straight_walk(**GOOD)


def walk(**changes):
    return lambda: FootstepPlan.straight_walk(**{**GOOD, **changes})


# -- FootstepPlan.straight_walk ------------------------------------------------------------------
@SETTINGS
@given(name=st.sampled_from(sorted(GOOD)), value=bad_number)
def test_straight_walk_refuses_non_numbers(name, value):
    refused(walk(**{name: value}), name, PlanError)


@SETTINGS
@given(name=st.sampled_from(["step_width", "step_duration", "dsp_duration"]), value=huge)
def test_straight_walk_refuses_out_of_range(name, value):
    refused(walk(**{name: value}), name, PlanError)


@SETTINGS
@given(length=huge)
@example(length=1e300)  # issue 10: accepted, then a QhullError in zmp_reference
def test_straight_walk_refuses_a_step_length_past_the_coordinate_cap(length):
    refused(walk(step_length=length), "step_length", PlanError)


@SETTINGS
@given(n=st.integers(MAX_SWINGS, 10**12))
@example(n=10**9)  # issue 10: hung
def test_straight_walk_caps_the_steps_before_building_them(n):
    exc = refused(walk(n_steps=n), "n_steps", PlanError, seconds=2.0, max_alloc_mb=1.0)
    assert str(MAX_SWINGS) in str(exc)


def test_the_caps_allow_the_benchmark_walks():
    FootstepPlan.straight_walk(1000, 0.1, 0.078, 1.5, 0.2)  # the benchmark's longest
    FootstepPlan.straight_walk(MAX_SWINGS - 1, 0.1, 0.078, 1.5, 0.2)


@SETTINGS
@given(value=st.one_of(st.text(max_size=4), st.integers(), st.just(0), st.just(object())))
@example(value="abc")  # issue 10: accepted, then an AttributeError far away
@example(value=0)  # silently replaced by the default sole before
def test_straight_walk_refuses_a_foot_shape_that_is_not_one(value):
    refused(walk(foot_shape=value), "foot_shape", PlanError)


@SETTINGS
@given(value=not_a_name)
def test_straight_walk_refuses_a_first_swing_that_is_not_a_foot(value):
    refused(walk(first_swing=value), "first_swing", PlanError)


@SETTINGS
@given(n=st.integers(1, 5), T=st.floats(MAX_PLAN_DURATION_S / 1.9, 1e300))
def test_straight_walk_caps_the_duration(n, T):
    refused(walk(n_steps=n, step_duration=T), "step_duration", PlanError)


# -- FootstepPlan, Footstep, FootShape -----------------------------------------------------------
def fields(p: FootstepPlan) -> dict:
    return {f.name: getattr(p, f.name) for f in dataclasses.fields(p)}


@SETTINGS
@given(
    name=st.sampled_from(["ssp_durations", "dsp_durations"]),
    value=st.one_of(not_a_number_sequence, st.just(iter([1.0])), st.just(3)),
)
def test_plan_refuses_bad_duration_sequences(name, value):
    refused(lambda: FootstepPlan(**{**fields(plan()), name: value}), name, PlanError)


@SETTINGS
@given(name=st.sampled_from(["initial_rest", "final_rest"]), value=st.one_of(bad_number, huge))
def test_plan_refuses_bad_rests(name, value):
    named = "duration" if isinstance(value, float) and value > MAX_PLAN_DURATION_S else name
    refused(lambda: FootstepPlan(**{**fields(plan()), name: value}), named, PlanError)


def test_plan_caps_an_endless_duration_iterator():
    endless = (0.5 for _ in iter(int, 1))
    refused(lambda: FootstepPlan(plan().footsteps, endless, ()), "ssp_durations", PlanError,
            seconds=2.0)  # fmt: skip


@SETTINGS
@given(
    value=st.one_of(st.integers(), st.none(), st.just("abc"), st.lists(st.integers(), max_size=3))
)
def test_plan_refuses_footsteps_that_are_not_footsteps(value):
    refused(lambda: FootstepPlan(**{**fields(plan()), "footsteps": value}), "footsteps", PlanError)


def test_plan_caps_the_footsteps_before_copying_them():
    class Endless:  # a huge "sequence": its length says too many, nothing is iterated
        def __len__(self):
            return 10**12

        def __iter__(self):
            raise AssertionError("iterated")

    refused(lambda: FootstepPlan(Endless(), (), ()), "footsteps", PlanError, seconds=2.0)


@SETTINGS
@given(value=st.one_of(st.text(max_size=4), st.integers(), st.just(object()), st.none()))
def test_plan_refuses_a_foot_shape_that_is_not_one(value):
    refused(
        lambda: FootstepPlan(**{**fields(plan()), "foot_shape": value}), "foot_shape", PlanError
    )


@SETTINGS
@given(value=not_a_name)
def test_footstep_refuses_a_foot_that_is_not_a_foot(value):
    refused(lambda: Footstep(value, (0.0, 0.0, 0.0)), "foot", PlanError)


@SETTINGS
@given(value=st.one_of(not_a_number_sequence, st.lists(huge, min_size=3, max_size=3)))
@example(value=[1e300, 0.0, 0.0])
@example(value=[True, False, True])
@example(value="123")
def test_footstep_refuses_bad_positions(value):
    refused(lambda: Footstep("left", value), "position", PlanError)


@SETTINGS
@given(name=st.sampled_from(["yaw", "roll", "pitch"]), value=bad_number)
def test_footstep_refuses_bad_angles(name, value):
    refused(lambda: Footstep("left", (0.0, 0.0, 0.0), **{name: value}), name, PlanError)


@SETTINGS
@given(name=st.sampled_from(["length", "width"]), value=st.one_of(bad_number, huge))
def test_foot_shape_refuses_bad_sides(name, value):
    refused(lambda: FootShape(**{name: value}), f"foot.{name}", PlanError)


# -- the jerk bound and the DSPs -----------------------------------------------------------------
JERK = {"max_jerk": 20.0, "max_com_speed": 0.2, "com_height": 0.3}


@SETTINGS
@given(name=st.sampled_from(["max_jerk", "com_height", "gravity"]), value=bad_number)
def test_jerk_bound_refuses_non_numbers(name, value):
    refused(lambda: plan().with_dsp_from_jerk_bound(**{**JERK, name: value}), name, JerkBoundError)


@SETTINGS
@given(value=st.one_of(not_a_number_sequence, st.just([0.1, 0.2, 0.3]), st.just([[0.1, 0.2]])))
@example(value="abc")  # issue 10: a raw ValueError
@example(value=[0.1, 0.2, 0.3])  # a raw broadcasting error
def test_jerk_bound_refuses_bad_com_speeds(value):
    if isinstance(value, (int, float)) and math.isfinite(value) and value >= 0:
        value = -1.0 - abs(value)
    refused(
        lambda: plan().with_dsp_from_jerk_bound(**{**JERK, "max_com_speed": value}),
        "max_com_speed",
        JerkBoundError,
    )


@SETTINGS
@given(value=st.one_of(bad_number, st.floats(-1e300, 0.999)))
@example(value=0.0)  # issue 10: all-zero DSPs
def test_peak_factor_below_one_is_refused(value):
    refused(lambda: plan().with_dsp_from_jerk_bound(**JERK, peak_factor=value), "peak_factor")
    refused(lambda: plan().required_dsp((0.4, 0.4), peak_factor=value), "peak_factor")


def test_jerk_bound_refuses_an_overflowing_bound():
    refused(lambda: max_zmp_speed(1e300, 1e300, 0.2), "max_jerk", JerkBoundError)


@SETTINGS
@given(name=st.sampled_from(["delta_x", "delta_y"]), value=bad_number)
def test_dsp_duration_refuses_non_numbers(name, value):
    args = {"delta_x": 0.1, "delta_y": 0.0, "com_height": 0.3, "max_jerk": 20, "max_com_speed": 0.2}
    refused(lambda: dsp_duration(**{**args, name: value}), name, JerkBoundError)


@SETTINGS
@given(value=st.one_of(not_a_number_sequence, st.just([0.1, 0.2])))
def test_with_dsp_durations_refuses_bad_sequences(value):
    refused(lambda: plan().with_dsp_durations(value), "dsp_durations", PlanError)


@SETTINGS
@given(value=not_a_bool)
def test_with_dsp_durations_refuses_a_non_bool_flag(value):
    refused(lambda: plan().with_dsp_durations(plan().dsp_durations, value), "keep_step_duration")


# -- zmp_reference, ZmpReference.from_samples ----------------------------------------------------
@SETTINGS
@given(dt=st.one_of(bad_number, huge, st.floats(-1.0, 0.0), st.floats(1e-300, 9e-7), st.just(60.5)))
@example(dt=True)  # accepted as 1 s before
def test_zmp_reference_refuses_bad_periods(dt):
    refused(lambda: zmp_reference(plan(), dt), "dt")


@SETTINGS
@given(dt=st.floats(2.6, 60.0))
def test_zmp_reference_needs_three_samples(dt):
    short = FootstepPlan.straight_walk(1, 0.1, 0.078, 1.0, initial_rest=0.0, final_rest=0.0)
    refused(lambda: zmp_reference(short, dt), "dt")  # issue 10: one sample reached numpy


@FEW
@given(n=st.integers(2000, MAX_SWINGS - 1))
def test_zmp_reference_caps_the_samples_before_allocating(n):
    long = FootstepPlan.straight_walk(n, 0.1, 0.078, 1.5)
    dt = long.duration / (MAX_SAMPLES * 1.5)  # 1.5 x the cap, all >= MIN_DT_S
    refused(lambda: zmp_reference(long, dt), "dt", seconds=5.0, max_alloc_mb=5.0)


@SETTINGS
@given(shape=not_a_name)
@example(shape=["linear"])  # issue 10: "unhashable type: 'list'"
def test_zmp_reference_refuses_shapes_that_are_not_names(shape):
    refused(lambda: zmp_reference(plan(), 0.05, shape), "shape")


@SETTINGS
@given(value=st.one_of(st.none(), st.integers(), st.text(max_size=3), st.just({})))
def test_zmp_reference_refuses_what_is_not_a_plan(value):
    refused(lambda: zmp_reference(value, 0.05), "plan", PlanError)


@SETTINGS
@given(size=st.floats(1e-12, 1e-9), x=st.floats(1e5, MAX_COORDINATE_M / 2))
def test_a_degenerate_support_polygon_is_a_plan_error(size, x):
    shape = FootShape(size, size)
    steps = tuple(Footstep(f, (x + i * size, s * size, 0.0)) for i, (f, s) in
                  enumerate([("right", -1), ("left", 1), ("right", -1)]))  # fmt: skip
    p = FootstepPlan(steps, (0.5,), (0.1, 0.1), foot_shape=shape)
    exc = typed_or_finite(lambda: zmp_reference(p, 0.05))
    assert isinstance(exc, (ZmpReference, PlanError)), exc  # never a QhullError


@SETTINGS
@given(
    zmp=st.one_of(
        not_a_number_sequence,
        st.just(np.zeros((1, 2))),  # issue 10: a one-sample reference
        st.just(np.zeros((2, 2))),
        st.just(np.zeros((4, 3))),
        st.just(np.full((3, 2), 1e300)),
        st.just([[0.0, "a"], [1.0, 2.0], [1.0, 2.0]]),
    )
)
def test_from_samples_refuses_bad_samples(zmp):
    refused(lambda: ZmpReference.from_samples(zmp, 0.05), "zmp")


@SETTINGS
@given(dt=st.one_of(bad_number, huge, st.just(0.0)))
@example(dt=1e300)  # accepted before: times 0, 1e300, 2e300
def test_from_samples_refuses_bad_periods(dt):
    refused(lambda: ZmpReference.from_samples(np.zeros((5, 2)), dt), "dt")


@SETTINGS
@given(
    polygon=st.one_of(
        not_a_number_sequence.filter(lambda v: v is not None),
        st.just(np.zeros((2, 2))),
        st.just(np.zeros(4)),
    )
)
def test_from_samples_refuses_bad_polygons(polygon):
    refused(lambda: ZmpReference.from_samples(np.zeros((5, 2)), 0.05, polygon), "polygon")


# -- LIPM ----------------------------------------------------------------------------------------
@SETTINGS
@given(
    name=st.sampled_from(["com_height", "gravity"]),
    value=st.one_of(bad_number, huge, st.floats(-1e300, 1e-4), st.floats(1001.0, 1e300)),
)
@example(name="com_height", value=1e300)  # issue 10: a ZeroDivisionError in a generator
@example(name="com_height", value=True)  # accepted as 1 m before
@example(name="com_height", value="0.3")  # accepted as 0.3 m before
def test_lipm_refuses_bad_heights_and_gravities(name, value):
    kw = {"com_height": 0.3, name: value}
    refused(lambda: LIPM(**kw), name)


@SETTINGS
@given(n=st.integers(0, 2), dt=st.one_of(st.just(0.05), bad_number))
def test_derivatives_need_three_samples_and_a_period(n, dt):
    name = "com" if isinstance(dt, float) and dt == 0.05 else "dt"
    refused(lambda: derivatives_from_positions(np.zeros((n, 2)), dt), name)
    refused(lambda: LIPM(0.3).zmp_from_samples(np.zeros((n, 2)), dt), name)


@SETTINGS
@given(dt=st.one_of(bad_number, st.floats(1.1e5, 1e300)))
def test_cart_table_refuses_bad_periods(dt):
    refused(lambda: LIPM(0.3).cart_table(dt), "dt")


# -- the registry and the generators' Params -----------------------------------------------------
@SETTINGS
@given(name=not_a_name)
@example(name=["convolution_sum"])  # issue 10: "unhashable type: 'list'"
def test_generator_names_must_be_names(name):
    refused(lambda: get_generator(name), "generator", ZmpBenchError)


def _bad_for(tp: typing.Any) -> st.SearchStrategy:
    """Bad values for a Params field of annotated type ``tp``."""
    args = set(typing.get_args(tp)) or {tp}
    junk = [st.just(object()), st.lists(st.integers(), min_size=1, max_size=2), st.just({"a": 1})]
    if float in args:  # numbers: never text, bools, None (unless allowed), NaN
        junk += [st.text(max_size=3), st.booleans(), non_finite]
        if type(None) not in args:
            junk.append(st.none())
    if int in args and float not in args:
        junk += [st.text(max_size=3), st.floats(allow_nan=False).filter(lambda v: not v.is_integer()), st.booleans(),
                 st.integers(10**13, 10**15), st.integers(-(10**6), 0)]  # fmt: skip
    if str in args:
        junk += [st.text(max_size=4).map(lambda s: f"x{s}"), st.none() if int not in args else
                 st.just(1.5)]  # fmt: skip
    if bool in args:
        junk += [st.integers(0, 1), st.text(max_size=3), st.none()]
    return st.one_of(*junk)


PARAM_FIELDS = [
    (gen, f.name, typing.get_type_hints(generator_class(gen).Params)[f.name])
    for gen in list_generators()
    for f in dataclasses.fields(generator_class(gen).Params)
]


@pytest.mark.parametrize(
    ("gen", "name", "tp"), PARAM_FIELDS, ids=[f"{g}.{n}" for g, n, _ in PARAM_FIELDS]
)
@FEW
@given(data=st.data())
def test_every_generator_parameter_refuses_bad_values(gen, name, tp, data):
    value = data.draw(_bad_for(tp))
    refused(lambda: get_generator(gen, **{name: value}), name, ParameterError)


@pytest.mark.parametrize("gen", list_generators())
@SETTINGS
@given(value=st.one_of(st.none(), st.integers(), st.just(np.zeros((3, 2))), st.just("ref")))
def test_generate_refuses_what_is_not_a_reference_or_a_model(gen, value):
    g = get_generator(gen)
    ref = zmp_reference(plan(), 0.05)
    refused(lambda: g.generate(value, LIPM(0.3)), "reference", ParameterError)
    refused(lambda: g.generate(ref, value), "model", ParameterError)
    refused(lambda: g.generate(ref, LIPM(0.3), online=value), "online", ParameterError)


WEIGHTS = {
    "preview_control": ("zmp_weight", "state_weight", "input_weight"),
    "linear_mpc": ("zmp_weight", "jerk_weight", "jerk_rate_weight"),
}
extreme = st.sampled_from([1e-300, 1e-200, 1e-30, 1e30, 1e100, 1e200, 1e300, 1.7e308])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the overflow being tested
@pytest.mark.parametrize("gen", sorted(WEIGHTS))
@FEW
@given(
    chosen=st.sets(st.integers(0, 2), min_size=1),
    values=st.lists(extreme, min_size=3, max_size=3),
)
@example(chosen={0}, values=[1e300, 1.0, 1.0])  # issue 10: LinAlgError from the Riccati equation
def test_extreme_weights_give_a_result_or_a_typed_error(gen, chosen, values):
    """Valid but extreme weights are not refused by Params (sweeps explore them); whatever
    reaches LinAlgError, OverflowError or a non-finite trajectory is a typed error."""
    params = {WEIGHTS[gen][i]: values[i] for i in chosen}
    if gen == "linear_mpc":
        params.update(max_iter=200, horizon=8)
    ref = zmp_reference(FootstepPlan.straight_walk(1, 0.1, 0.078, 0.8, 0.2, initial_rest=0.4,
                                                   final_rest=0.4), 0.05)  # fmt: skip
    out = typed_or_finite(lambda: get_generator(gen, **params).generate(ref, LIPM(0.3)))
    if isinstance(out, ZmpBenchError):
        assert isinstance(out, (ParameterError, SolverError)), out
        if isinstance(out, ParameterError):
            assert any(n in str(out) for n in WEIGHTS[gen]), out
    else:
        assert np.all(np.isfinite(out.com)) and math.isfinite(out.max_zmp_error)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the overflow being tested
@pytest.mark.parametrize("gen", list_generators())
@FEW
@given(height=st.sampled_from([1e-3, 100.0]), dt=st.sampled_from([0.01, 0.05, 0.5]))
def test_extreme_models_give_a_result_or_a_typed_error(gen, height, dt):
    p = FootstepPlan.straight_walk(1, 0.1, 0.078, 3.0, 0.5, initial_rest=1.0, final_rest=1.0)
    params = {"period": None, "horizon": 8, "max_iter": 500} if gen == "linear_mpc" else {}
    out = typed_or_finite(
        lambda: get_generator(gen, **params).generate(zmp_reference(p, dt), LIPM(height))
    )
    if not isinstance(out, ZmpBenchError):
        assert np.all(np.isfinite(out.com))


def test_a_kernel_ratio_that_rounds_to_one_is_a_parameter_error():
    from generators.convolution_sum import kernel, kernel_ratio

    refused(lambda: kernel_ratio(LIPM(0.3), 1e-300), "dt", ParameterError)  # was ZeroDivisionError
    refused(lambda: kernel(LIPM(100.0, 1e-3), 1e-6), "tail_tolerance", ParameterError)
    refused(lambda: kernel_ratio(LIPM(0.3), 1e4, "continuous"), "dt", ParameterError)


def test_preview_window_is_capped_before_the_gains_loop():
    g = get_generator("preview_control", preview_time=60.0)
    refused(lambda: g.setup(LIPM(0.3), 1e-5), "preview_time", ParameterError, seconds=2.0)


@SETTINGS
@given(period=st.one_of(huge.filter(lambda v: v > 0), st.floats(100.01, 1e6)))
@example(period=1e300)  # an OverflowError before
def test_mpc_period_is_capped(period):
    g = get_generator("linear_mpc", period=period)
    refused(lambda: g.setup(LIPM(0.3), 0.05), "period", ParameterError, seconds=2.0)


@SETTINGS
@given(dt=st.one_of(bad_number, st.floats(-1.0, 0.0)))
def test_generator_setups_refuse_bad_periods(dt):
    for gen in list_generators():
        refused(lambda gen=gen: get_generator(gen).setup(LIPM(0.3), dt), "dt", ValidationError)


def test_an_overflowing_terminal_cost_is_a_parameter_error():
    g = get_generator("linear_mpc", jerk_weight=0.0, jerk_rate_weight=1e300, terminal_cost=True)
    refused(lambda: g.setup(LIPM(0.3), 0.05), "jerk_rate_weight", ParameterError)


# -- messages ------------------------------------------------------------------------------------
def test_messages_quote_huge_values_short_and_fast():
    value = list(range(10**6))
    exc = refused(lambda: Footstep("left", value), "position", PlanError, seconds=2.0)
    assert len(str(exc)) < 600
    assert exc.value is value


def test_messages_quoting_other_text_stay_on_one_line():
    exc = ValidationError("x", 1, "something", "line one\nline two")
    assert "\n" not in str(exc)
