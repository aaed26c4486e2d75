"""The robustness study's parts that need no simulator: the bisection, the bounds, the
configuration's checks, resumability and the command's bad input (issue 13, section 3)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.cli import main
from analysis.robustness import runner
from analysis.robustness.bisection import (
    evaluations_needed,
    largest_survived,
    tolerance,
)
from analysis.robustness.bounds import distance_to_edge, finite_push_factor, impulse_bound
from analysis.robustness.cells import PRESETS, RandomSets, StudyConfig, cell_key, preset
from analysis.sweep import read_journal
from analysis.sweep_executors import SerialExecutor
from zmpbench.errors import ParameterError
from zmpbench.robots import get_robot
from zmpbench.sim.disturbances import standing_push_bound


# -- bisection -------------------------------------------------------------------------------------
def threshold(limit: float, calls: list | None = None):
    """A survival function that survives up to ``limit`` N s (monotone), counting its calls."""

    def fn(j: float):
        if calls is not None:
            calls.append(j)
        return (j <= limit, None if j <= limit else "fall")

    return fn


@settings(max_examples=100, deadline=None)
@given(
    limit=st.floats(0.2, 5.9),
    low=st.floats(0.05, 0.19),
    high=st.floats(6.0, 50.0),
    rel=st.floats(0.0, 0.2),
    abs_tol=st.floats(0.01, 0.5),
)
def test_bisection_brackets_the_limit_within_tolerance(limit, low, high, rel, abs_tol):
    calls: list[float] = []
    b = largest_survived(threshold(limit, calls), low, high, rel, abs_tol)
    assert b.status == "bracketed"
    # the answer survived, the upper end did not, the limit lies between, within the tolerance
    assert b.lower == b.value <= limit < b.upper
    assert b.upper - b.lower <= tolerance(b.lower, rel, abs_tol) + 1e-12
    # a monotone bracket: every survived probe <= every failed probe
    ok = [j for j, s, _ in b.evaluations if s]
    bad = [j for j, s, _ in b.evaluations if not s]
    assert max(ok) < min(bad)
    assert len(calls) == len(b.evaluations) <= evaluations_needed(low, high, abs_tol)
    assert b.failed_by == "fall"


def test_bisection_outside_the_bracket():
    below = largest_survived(threshold(0.1), 0.5, 5.0)
    assert (below.status, below.value, below.upper, len(below.evaluations)) == (
        "below_bracket", 0.0, 0.5, 1)  # fmt: skip
    above = largest_survived(threshold(9.0), 0.5, 5.0)
    assert (above.status, above.value, above.upper) == ("above_bracket", 5.0, None)


def test_bisection_records_how_the_upper_walk_ended():
    b = largest_survived(lambda j: (j < 1.0, None if j < 1.0 else "ik"), 0.1, 4.0)
    assert b.failed_by == "ik"


@pytest.mark.parametrize(
    "low, high", [(0.0, 1.0), (-1.0, 1.0), (2.0, 1.0), (1.0, 1.0), (0.1, 201.0),
                  (math.nan, 1.0), (0.1, math.inf), ("a", 1.0)],
)  # fmt: skip
def test_bad_brackets_are_typed_errors(low, high):
    with pytest.raises(ParameterError):
        largest_survived(threshold(1.0), low, high)
    with pytest.raises(ParameterError):
        StudyConfig(bracket=(low, high))


@pytest.mark.parametrize("rel, abs_tol", [(-0.1, 0.05), (1.0, 0.05), (0.05, 0.0), (0.05, 10.0)])
def test_bad_tolerances_are_typed_errors(rel, abs_tol):
    with pytest.raises(ParameterError):
        largest_survived(threshold(1.0), 0.1, 4.0, rel, abs_tol)


# -- bounds ----------------------------------------------------------------------------------------
def test_bound_matches_the_published_value():
    # ../shared/docs/robustness-notes.md and issue 13: m 7.12 kg, H 0.236 m, pads at +-40 mm ->
    # omega ~ 6.44 1/s and J_max ~ 1.84 N s forward ("about 1.8 N s")
    assert impulse_bound(7.12, 0.236, 0.040, 9.81) == pytest.approx(1.84, abs=0.005)
    assert math.sqrt(9.81 / 0.236) == pytest.approx(6.44, abs=0.01)


def test_standing_bound_is_m_omega_d_of_the_robot_interface():
    robot = get_robot("hoap2")
    pads = np.asarray(robot.sole.pad_offsets)
    d = pads[:, 0].max()  # forward: the front pads' x
    h = robot.walking_com_height()[0]
    assert standing_push_bound(robot, 0.0) == pytest.approx(
        impulse_bound(robot.total_mass, h, d, 9.81), rel=1e-12
    )
    # the capture point at rest moves J / (m omega): at the bound it reaches the edge
    omega = math.sqrt(9.81 / h)
    assert standing_push_bound(robot, 0.0) / (robot.total_mass * omega) == pytest.approx(d)


def test_finite_push_factor_integrates_the_capture_point():
    from scipy.integrate import solve_ivp

    omega, m, d = 6.44, 7.12, 0.04
    for duration in (0.02, 0.1, 0.3):
        j = impulse_bound(m, 9.81 / omega**2, d, 9.81) * finite_push_factor(omega, duration)
        f = j / duration  # constant force; ZMP on the edge p = d throughout; xi(0) = 0
        sol = solve_ivp(lambda t, xi, f=f: omega * (xi - d) + f / (m * omega), (0, duration), [0.0],
                        rtol=1e-11, atol=1e-13)  # fmt: skip
        assert sol.y[0, -1] == pytest.approx(d, abs=1e-8)  # exactly reaches the edge
    assert finite_push_factor(omega, 1e-6) == pytest.approx(1.0, abs=1e-5)


def test_distance_to_edge_of_a_square():
    sq = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    assert distance_to_edge(sq, [0.0, 0.0], 0.0) == pytest.approx(1.0)
    assert distance_to_edge(sq, [0.5, 0.0], 180.0) == pytest.approx(1.5)
    assert distance_to_edge(sq, [0.0, 0.0], 45.0) == pytest.approx(math.sqrt(2.0))
    assert distance_to_edge(sq, [1.5, 0.0], 0.0) == pytest.approx(-0.5)
    assert impulse_bound(7.0, 0.2, -0.5) == 0.0


@pytest.mark.parametrize("args", [(0.0, 0.2, 0.04), (7.0, 0.0, 0.04), (7.0, 0.2, math.nan),
                                  (7.0, 0.2, 0.04, -9.81)])  # fmt: skip
def test_bad_bound_inputs(args):
    with pytest.raises(ParameterError):
        impulse_bound(*args)


# -- configuration ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "field, value",
    [("directions", (360.0,)), ("directions", (-1.0,)), ("directions", (0.0, 0.0)),
     ("directions", ()), ("directions", "0,90"), ("directions", (math.nan,)),
     ("phases", ("mid_stance",)), ("phases", ("mid_single", "mid_single")),
     ("modes", ("closed_loop",)), ("terrains", ("moon",)), ("generators", ("nope",)),
     ("engine", "ode"), ("stabilizer", "identity"), ("duration", 0.0), ("n_steps", 1)],
)  # fmt: skip
def test_bad_configuration_is_a_typed_error(field, value):
    with pytest.raises(ParameterError) as err:
        StudyConfig(**{field: value})
    assert err.value.value is not None or value is None


@pytest.mark.parametrize("field, value", [("seeds", (-1,)), ("seeds", (1.5,)), ("walks", 0),
                                          ("impulse_low", 0.0), ("impulse_high", 0.1)])  # fmt: skip
def test_bad_random_sets(field, value):
    with pytest.raises(ParameterError):
        RandomSets(**{field: value})


def test_full_preset_holds_the_issue_table():
    full = PRESETS["full"]
    assert len(full.directions) == 8 and len(full.phases) == 4
    assert {"standing", "flat", "stairs_up", "slope_transition"} <= set(full.terrains)
    # re-planning only for generators whose capabilities say they re-plan
    assert "replan" not in full.modes_of("smoothed_reference")
    assert "replan" not in full.modes_of("convolution_sum")
    assert "replan" in full.modes_of("linear_mpc")
    keys = [cell_key(c) for c in full.cells()]
    assert len(keys) == len(set(keys))
    with pytest.raises(ParameterError):
        preset("huge")


def test_the_clamped_ik_mode_is_asked_for_and_re_plans_with_clamped_legs():
    """``replan_clamp`` is not in the default modes (the full table stays the issue's); asked
    for, it runs for re-planning generators only, re-planning with ``ik_limits = "clamp"``."""
    from analysis.robustness.walks import walk_settings

    assert "replan_clamp" not in PRESETS["full"].modes
    config = preset("full", modes=("open_loop", "replan_clamp"))
    assert config.modes_of("linear_mpc") == ["open_loop", "replan_clamp"]
    assert config.modes_of("convolution_sum") == ["open_loop"]
    s = walk_settings(config, "replan_clamp")
    assert s.feedback.mode == "replan" and s.feedback.ik_limits == "clamp"
    assert walk_settings(config, "replan").feedback.ik_limits == "stop"


def test_generator_params_build_the_study_s_generator_and_leave_old_studies_alone():
    """``--param linear_mpc:zmp_margin=0.01``: typed, checked, recorded in study.json only when
    set (a study written before the field existed holds the same document), and bad values are
    the generator's typed errors."""
    from analysis.robustness.command import _param
    from analysis.robustness.runner import config_doc

    config = preset("full", generators=("linear_mpc",),
                    generator_params=(_param("linear_mpc:zmp_margin=0.01"),))  # fmt: skip
    assert config.params_of("linear_mpc") == {"zmp_margin": 0.01}
    assert config_doc(config)["generator_params"] == [["linear_mpc", [["zmp_margin", 0.01]]]]
    assert "generator_params" not in config_doc(PRESETS["full"])
    for bad, name in [((("linear_mpc", (("zmp_margin", "-1"),)),), "linear_mpc.zmp_margin"),
                      ((("preview_control", ()),), "generator_params"),
                      ("x", "generator_params")]:  # fmt: skip
        with pytest.raises(ParameterError) as err:
            preset("full", generators=("linear_mpc",), generator_params=bad)
        assert err.value.name == name
    with pytest.raises(ParameterError):
        _param("linear_mpc")


def test_the_generators_past_the_paper_are_in_the_study_where_they_can_walk():
    """Issue 14: both new generators enter the study; herdt_mpc chooses footsteps on flat ground
    only (a typed error elsewhere), so it gets standing and flat cells and none on the others."""
    config = dataclasses.replace(
        PRESETS["full"], generators=("herdt_mpc", "variable_height_nmpc"), random=None
    )
    terrains = {(g["generator"], g["terrain"]) for g in config.groups()}
    assert {t for g, t in terrains if g == "herdt_mpc"} == {"standing", "flat"}
    assert {t for g, t in terrains if g == "variable_height_nmpc"} == set(config.terrains)
    assert "replan" in config.modes_of("herdt_mpc") and "replan" in config.modes_of(
        "variable_height_nmpc"
    )


# -- resumability ----------------------------------------------------------------------------------
def _fake_task(task):
    kind, payload = task
    _fake_task.calls += 1
    if kind == "bisect":
        config, group, dirs = payload
        return [{"key": cell_key(dict(group, direction_deg=d)), **group, "direction_deg": d,
                 "impulse_ns": 1.0 + d / 360.0, "upper_ns": 1.1, "status": "bracketed",
                 "failed_by": "fall", "bound_ns": 1.5, "bound_finite_ns": 2.0,
                 "above_bound": False, "above_finite_bound": False, "step": None,
                 "onset_s": 1.0, "walks": 3, "sim_s": 6.0, "wall_s": 1.0} for d in dirs]  # fmt: skip
    config, item = payload
    return [{"key": cell_key(item), **item, "walks": 2, "survived": item["seed"] % 2,
             "survival_rate": (item["seed"] % 2) / 2}]  # fmt: skip


def test_second_run_does_no_work(tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "run_task", _fake_task)
    _fake_task.calls = 0
    config = preset("ci", random=RandomSets(seeds=(0, 1), walks=2, terrains=("standing",)))
    first = runner.run_study(config, tmp_path, SerialExecutor(), progress=False)
    n_cells = len(config.cells()) + len(config.random_tasks())
    assert first.executed == n_cells and first.skipped == 0
    calls = _fake_task.calls
    second = runner.run_study(config, tmp_path, SerialExecutor(), progress=False)
    assert (second.executed, second.skipped, _fake_task.calls) == (0, n_cells, calls)
    assert second.bisection == first.bisection
    # an interrupted study: one cell's row lost -> only that group runs again
    journal = tmp_path / runner.JOURNAL
    lines = journal.read_bytes().splitlines(keepends=True)
    journal.write_bytes(b"".join(lines[1:]))
    third = runner.run_study(config, tmp_path, SerialExecutor(), progress=False)
    assert third.executed == 1 and _fake_task.calls == calls + 1
    assert len(read_journal(journal)) == n_cells
    import pyarrow.parquet as pq

    assert pq.read_table(tmp_path / "bisection.parquet").num_rows == len(config.cells())
    assert (tmp_path / "report.md").read_text().count("polar_") >= 1
    # another configuration on the same folder is refused
    with pytest.raises(ParameterError):
        runner.run_study(preset("ci", directions=(0.0,)), tmp_path, SerialExecutor())


@pytest.mark.parametrize(
    "argv",
    [["--directions", "0,400"], ["--directions", "north"], ["--phases", "mid_stance"],
     ["--bracket", "3,1"], ["--bracket", "1"], ["--modes", "closed"],
     ["--stabilizer", "identity"], ["--stabilizer", "nope"],
     ["--param", "linear_mpc"], ["-g", "linear_mpc", "--param", "linear_mpc:zmp_margin=-1"]],
)  # fmt: skip
def test_command_bad_input_exit_code_2(argv, tmp_path, capsys):
    assert main(["robustness", "--out", str(tmp_path / "o"), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "robustness" in err


def _scenario_row(generator, mode, value, direction=0.0, status="bracketed"):
    return {"generator": generator, "mode": mode, "terrain": "flat", "phase": "mid_single",
            "direction_deg": direction, "impulse_ns": value, "status": status,
            "failed_by": "fall", "bound_ns": 2.0, "step": 3, "onset_s": 6.4}  # fmt: skip


def test_the_report_flags_scenarios_where_the_baseline_does_as_well():
    """A baseline within the stopping width of the best pattern generator is flagged; one
    below it, or a scenario whose baseline walk fails unpushed, is not (issue 13, section 0)."""
    from analysis.robustness.cells import StudyConfig
    from analysis.robustness.report import non_discriminating, render

    rows = [
        # 0 deg: the baseline 1.97 vs the best 2.0 (width 0.1): does not discriminate
        _scenario_row("linear_mpc", "open_loop", 2.0), _scenario_row("convolution_sum", "open_loop", 1.5),
        _scenario_row("smoothed_reference", "open_loop", 1.97),
        # 90 deg: the baseline 1.85 < 2.0 - 0.1: discriminates
        _scenario_row("linear_mpc", "open_loop", 2.0, 90.0),
        _scenario_row("smoothed_reference", "open_loop", 1.85, 90.0),
        # 180 deg: the baseline's unpushed walk fails: no verdict
        _scenario_row("linear_mpc", "open_loop", 2.0, 180.0),
        _scenario_row("smoothed_reference", "open_loop", None, 180.0, "unpushed_fails"),
        # another mode is compared within its mode only
        _scenario_row("linear_mpc", "stabilizer", 3.0), _scenario_row("smoothed_reference", "stabilizer", 2.0),
    ]  # fmt: skip
    assert non_discriminating(rows, 0.05, 0.05) == [("flat", "mid_single", "open_loop", 0.0)]
    config = StudyConfig(generators=("linear_mpc", "convolution_sum", "smoothed_reference"),
                         terrains=("flat",), directions=(0.0, 90.0, 180.0), random=None)  # fmt: skip
    text = render(config, rows, [], [])
    assert "Does not discriminate" in text and "open_loop at 0 deg." in text
    assert "1 of the 3 the baseline was searched in" in text


def test_polar_lines_leave_gaps_for_cells_without_a_value():
    """A cell whose unpushed walk fails is a gap (NaN), never a zero impulse; a terrain and phase
    without any value draws no line."""
    import math

    from analysis.robustness.report import polar_lines

    rows = [_scenario_row("linear_mpc", "open_loop", 2.0, d) for d in (0.0, 180.0)]
    rows[1]["impulse_ns"], rows[1]["status"] = None, "unpushed_fails"
    stairs = [dict(_scenario_row("linear_mpc", "open_loop", None, d, "unpushed_fails"),
                   terrain="stairs_up") for d in (0.0, 180.0)]  # fmt: skip
    lines = polar_lines(rows + stairs, "linear_mpc", "open_loop", (0.0, 90.0, 180.0))
    assert [label for label, *_ in lines] == ["flat, mid_single"]
    _, ds, val, bnd = lines[0]
    assert ds == [0.0, 180.0] and val[0] == 2.0 and math.isnan(val[1]) and bnd == [2.0, 2.0]
