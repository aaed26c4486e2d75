"""Run specs: stable keys, typed parameters, and rows equal to the metrics functions' numbers."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from analysis import runs
from analysis.metrics import summary
from analysis.runs import (
    TIMING_COLUMNS,
    PlanSettings,
    RunSpec,
    build_plan,
    coerce,
    coerce_params,
    execute,
    known_terrains,
    split_params,
)
from zmpbench import LIPM, get_generator, list_generators, zmp_reference
from zmpbench.errors import ParameterError, SolverError
from zmpbench.terrain import list_terrains

SHORT = PlanSettings(n_steps=1, initial_rest=0.5, final_rest=0.5)


def test_key_is_stable_and_order_free():
    """Same spec -> same key, whatever the order of the parameters; pickling keeps it."""
    a = RunSpec.make("linear_mpc", {"horizon": 32, "jerk_weight": 2.0}, plan=SHORT)
    b = RunSpec.make("linear_mpc", {"jerk_weight": 2.0, "horizon": "32"}, plan=SHORT)
    assert a == b and a.key == b.key
    assert pickle.loads(pickle.dumps(a)).key == a.key
    assert len(a.key) == 16 and int(a.key, 16) >= 0


@pytest.mark.parametrize(
    "change",
    [
        {"params": {"horizon": 33}},
        {"plan": PlanSettings(n_steps=2, initial_rest=0.5, final_rest=0.5)},
        {"seed": 1},
        {"mode": "sim"},
    ],
)
def test_key_changes_with_the_spec(change):
    base = {"generator": "linear_mpc", "params": {"horizon": 32}, "plan": SHORT}
    assert RunSpec.make(**{**base, **change}).key != RunSpec.make(**base).key


def test_coerce_follows_the_annotation():
    assert coerce("h", int, "32") == 32 and isinstance(coerce("h", int, "32"), int)
    assert coerce("p", float | None, "none") is None
    assert coerce("p", float | None, "0.2") == 0.2
    assert coerce("t", str | int, "30") == 30
    assert coerce("t", str | int, "paper") == "paper"
    assert coerce("c", bool, "false") is False
    assert coerce("w", float, 10000) == 1e4 and isinstance(coerce("w", float, 10000), float)
    with pytest.raises(ParameterError, match=r"h = 'abc'.*type int"):
        coerce("h", int, "abc")
    with pytest.raises(ParameterError, match="type int"):
        coerce("h", int, True)


def test_unknown_parameter_names_the_known_ones():
    with pytest.raises(ParameterError, match=r"linear_mpc\.horizn.*'horizon'"):
        coerce_params("linear_mpc", {"horizn": 3})


def test_out_of_range_parameter_names_its_range():
    with pytest.raises(ParameterError, match=r"horizon = -3.*\[1, 2000\]"):
        RunSpec.make("linear_mpc", {"horizon": "-3"})


def test_split_params_by_name_and_by_generator():
    per = split_params(
        ["linear_mpc", "preview_control"], {"zmp_weight": "2", "linear_mpc.horizon": "8"}
    )
    assert per == {
        "linear_mpc": {"zmp_weight": 2.0, "horizon": 8},
        "preview_control": {"zmp_weight": 2.0},
    }
    with pytest.raises(ParameterError, match="horizon"):
        split_params(["preview_control"], {"horizon": 8})
    with pytest.raises(ParameterError, match="a generator being run"):
        split_params(["preview_control"], {"linear_mpc.horizon": 8})


def test_terrains_are_every_registered_one_and_reject_unknown():
    assert known_terrains() == list_terrains() and "stairs_up" in known_terrains()
    with pytest.raises(ParameterError, match=r"terrain = 'moon'.*flat"):
        RunSpec.make("convolution_sum", terrain="moon")


def test_plan_settings_reject_bad_values():
    with pytest.raises(ParameterError, match=r"plan\.dsp_duration = 2.*\[0, 1\.5\)"):
        PlanSettings(dsp_duration=2.0)
    with pytest.raises(ParameterError, match=r"plan\.shape = 'wave'"):
        PlanSettings(shape="wave")


@pytest.mark.parametrize("name", list_generators())
def test_model_row_equals_the_metrics_functions(name):
    """The row's plan columns are analysis.metrics.summary of the same generation."""
    spec = RunSpec.make(name, plan=SHORT)
    row = execute(spec)
    plan = build_plan(spec)
    ref = zmp_reference(plan, SHORT.dt, SHORT.shape)
    traj = get_generator(name).generate(ref, LIPM(SHORT.height()))
    s = summary(traj, include_params=False)
    assert row["key"] == spec.key and row["status"] == "planned"
    for col in [
        "plan_zmp_error_rms_norm_m",
        "plan_zmp_error_max_x_m",
        "plan_support_margin_min_m",
        "plan_jerk_max_abs_y_m_s3",
        "plan_com_speed_peak_m_s",
    ]:
        assert row[col] == pytest.approx(s[col], rel=1e-12, abs=1e-15), col
    assert row["plan_jerk_max_abs_m_s3"] == max(
        s["plan_jerk_max_abs_x_m_s3"], s["plan_jerk_max_abs_y_m_s3"]
    )
    assert row["plan_jerk_within_bound"] == (row["plan_jerk_max_abs_m_s3"] <= SHORT.max_jerk)
    assert row["plan_dsp_max_s"] == pytest.approx(max(ref.plan.dsp_durations))
    assert all(k.startswith("param.") for k in row if k.startswith("param"))


def test_rows_are_deterministic_apart_from_timings():
    spec = RunSpec.make("preview_control", plan=SHORT)
    a, b = execute(spec), execute(spec)
    for k in TIMING_COLUMNS:
        a.pop(k, None), b.pop(k, None)
    assert a == b


def test_fixed_dsp_has_no_bound_to_check():
    spec = RunSpec.make("convolution_sum", plan=PlanSettings(n_steps=1, dsp_duration=0.3))
    row = execute(spec)
    assert row["jerk_bound_m_s3"] is None and row["plan_jerk_within_bound"] is None
    assert row["plan_dsp_max_s"] == pytest.approx(0.3)


def test_a_zmpbench_error_in_a_run_is_an_error_row(monkeypatch):
    def fail(spec):
        raise SolverError(1.25, "primal infeasible", "osqp")

    monkeypatch.setattr(runs, "_run_model", fail)
    row = execute(RunSpec.make("linear_mpc", plan=SHORT))
    assert row["status"] == "error"
    assert "primal infeasible" in row["error"] and "1.250" in row["error"]


@pytest.mark.slow
def test_sim_row_equals_the_walk_metrics():
    """A 2-swing walk: the measured columns are walk_summary of the same (deterministic) walk."""
    from analysis.walk_metrics import walk_summary
    from zmpbench.sim import simulate_walk

    spec = RunSpec.make("convolution_sum", plan=SHORT, mode="sim")
    row = execute(spec)
    res = simulate_walk(
        build_plan(spec), "convolution_sum", {}, generator_dt=SHORT.dt, com_height=SHORT.height()
    )
    w = walk_summary(res)
    assert row["fell"] == w["fell"] and row["steps_completed"] == w["steps_completed"]
    assert row["status"] == ("fell" if w["fell"] else "walked" if w["completed"] else "stopped")
    for col in ("meas_jerk_max_abs_m_s3", "meas_zmp_error_rms_x_m", "meas_zmp_margin_min_ss_m"):
        assert row[col] == pytest.approx(w[col], rel=1e-12), col
    v = np.gradient(res.com[:, :2], res.physics_dt, axis=0)
    assert row["meas_com_speed_peak_m_s"] == pytest.approx(np.max(np.linalg.norm(v, axis=1)))
    assert row["real_time_factor"] > 0
