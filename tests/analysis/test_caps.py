"""The caps of a run and of a sweep (docs/bad-input.md): what fits, what is refused, and how."""

from __future__ import annotations

import re
import time

import pytest

from analysis import runs
from analysis.runs import PlanSettings, RunSpec, build_plan, is_bad_input
from analysis.sweep import (
    MAX_RUNS,
    MAX_RUNS_LIMIT,
    check_scheduler,
    check_workers,
    grid_specs,
    parse_terrain_value,
)
from zmpbench.errors import ParameterError


def test_the_benchmark_walks_fit_the_caps():
    """The 1,000-step walks of analysis.benchmark at its finest period, in both modes."""
    plan = PlanSettings(n_steps=1000, dt=0.005)
    for mode in ("model", "sim"):
        assert build_plan(RunSpec.make("convolution_sum", plan=plan, mode=mode)).n_swings == 1001


@pytest.mark.parametrize(
    ("field", "ok", "bad", "message"),
    [
        ("n_steps", runs.MAX_STEPS, runs.MAX_STEPS + 1, "[1, 9999] (cap MAX_STEPS)"),
        ("step_length", -1.0, 1.01, "[-1, 1] m"),
        ("step_width", 1.0, 0.0, "(0, 1] m"),
        ("step_duration", 60.0, 61.0, "(0, 60] s"),
        ("max_jerk", 1e6, 1.1e6, "(0, 1e+06] m/s^3"),
        ("max_com_speed", 0.0, 10.5, "[0, 10] m/s"),
        ("dt", 1.0, 1.5, "(0, 1] s"),
        ("com_height", 0.01, 1e300, "[0.01, 10] m"),
        ("initial_rest", 3600.0, 3601.0, "[0, 3600] s"),
        ("final_rest", 0.0, float("nan"), "a finite number"),
    ],
)
def test_plan_fields_have_ranges_and_caps(field, ok, bad, message):
    assert getattr(PlanSettings(**{field: ok}), field) == ok
    with pytest.raises(ParameterError, match=rf"plan\.{field} = .*{re.escape(message)}"):
        PlanSettings(**{field: bad})


def test_too_few_or_too_many_samples_name_the_period_and_the_cap():
    with pytest.raises(ParameterError, match=r"plan\.dt = 1\.0 .*at least 4 samples"):
        short = PlanSettings(n_steps=1, step_duration=0.5, dsp_duration=0.1, dt=1.0,
                             initial_rest=0, final_rest=0)  # fmt: skip
        build_plan(RunSpec.make("convolution_sum", plan=short))
    with pytest.raises(ParameterError, match=r"at most 2,000,000 samples \(cap MAX_SAMPLES\)"):
        build_plan(RunSpec.make("convolution_sum", plan=PlanSettings(n_steps=1000, dt=1e-4)))


def test_a_simulated_walk_has_a_physics_step_cap():
    sim = runs.SimSettings().replace({"timing.physics_dt": 1e-4, "timing.generator_dt": 0.05})
    spec = RunSpec.make("convolution_sum", plan=PlanSettings(n_steps=300), mode="sim", sim=sim)
    with pytest.raises(ParameterError, match=r"4,000,000 physics steps \(cap MAX_PHYSICS_STEPS\)"):
        build_plan(spec)
    assert build_plan(RunSpec.make("convolution_sum", plan=PlanSettings(n_steps=300), sim=sim))
    spec = RunSpec.make("convolution_sum", plan=PlanSettings(n_steps=3000), mode="sim")
    with pytest.raises(ParameterError, match=r"at most 3600 s \(cap MAX_SIMULATED_TIME_S\)"):
        build_plan(spec)


def test_seeds_are_capped_where_the_tables_and_the_walk_hold_them():
    assert RunSpec.make("convolution_sum", seed=runs.MAX_SEED).seed == 2**63 - 1
    with pytest.raises(ParameterError, match=r"seed = 18446744073709551616"):
        RunSpec.make("convolution_sum", seed=2**64)


def test_a_grid_larger_than_max_runs_is_refused_before_any_spec_is_built():
    grid = {"max_jerk": ["20", "30", "40"]}
    assert len(grid_specs(["convolution_sum"], grid=grid, max_runs=3)) == 3
    with pytest.raises(ParameterError, match=r"grid size = 3 .*at most 2 runs.*3 max_jerk"):
        grid_specs(["convolution_sum"], grid=grid, max_runs=2)
    # a param axis counts for the generators that have it only: 2 x 2 + 2 = 6
    two = {"max_jerk": ["20", "30"], "param.horizon": ["8", "16"]}
    with pytest.raises(ParameterError, match=r"grid size = 6 "):
        grid_specs(["linear_mpc", "convolution_sum"], grid=two, max_runs=5)
    million = {"max_jerk": [str(20 + i / 1000) for i in range(1000)],
               "step_length": [str(0.05 + i / 1e5) for i in range(1000)]}  # fmt: skip
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match=rf"grid size = 1000000 .*at most {MAX_RUNS:,} runs"):
        grid_specs(["convolution_sum"], grid=million)
    assert time.perf_counter() - t0 < 5
    for bad in (0, -1, MAX_RUNS_LIMIT + 1, 2.5, True, "10"):
        with pytest.raises(ParameterError, match="max_runs"):
            grid_specs(["convolution_sum"], grid=grid, max_runs=bad)


@pytest.mark.parametrize(
    "address", ["tcp://127.0.0.1:8786", "localhost:8786", "tls://h.example:1", "inproc://x/1"]
)
def test_scheduler_addresses_of_every_form_pass_the_check(address):
    assert check_scheduler(address) == address


@pytest.mark.parametrize(
    "address", ["", " ", "nope", "tcp://host", "tcp://:8786", "ftp://h:1", "tcp://h:0",
                "tcp://h:65536", "tcp://h:80a", "tcp://a b:1", None, 8786],
)  # fmt: skip
def test_bad_scheduler_addresses_are_refused_before_connecting(address):
    with pytest.raises(ParameterError, match="--scheduler"):
        check_scheduler(address)


def test_workers_are_capped():
    assert check_workers(256) == 256
    for bad in (0, 257, -1, 1.5, "2", None, True):
        with pytest.raises(ParameterError, match=r"--workers .*\[1, 256\]"):
            check_workers(bad)


def test_terrain_values_must_be_finite_numbers():
    assert parse_terrain_value("0.02") == 0.02 and parse_terrain_value("abc") == "abc"
    for bad in ("nan", "inf", "-inf", "1e400"):
        with pytest.raises(ParameterError, match=r"--terrain-param height = .*a finite number"):
            parse_terrain_value(bad, "--terrain-param height")


def test_error_rows_say_whether_a_value_was_refused():
    assert is_bad_input("ParameterError: linear_mpc.period = 0.1 is not accepted")
    assert is_bad_input("UnknownGeneratorError: unknown generator 'x'")
    assert is_bad_input("CapabilityError: generator 'x' has no capability")
    assert not is_bad_input("SolverError: osqp failed at t = 1.250 s")
    assert not is_bad_input(None) and not is_bad_input("")
