"""The report: its numbers are the metrics functions' numbers; the paper's claims as rows."""

from __future__ import annotations

import pytest

from analysis.metrics import summary
from analysis.report import MAIN_COLUMNS, claims, outcome, report_markdown
from analysis.runs import PlanSettings, build_plan, execute
from analysis.sweep import grid_specs
from analysis.tables import format_value
from zmpbench import LIPM, get_generator, zmp_reference

SHORT = PlanSettings(n_steps=1, initial_rest=0.5, final_rest=0.5)


def _table(md: str, heading: str) -> list[dict[str, str]]:
    """The Markdown table after ``heading`` as dicts of cell text."""
    block = md.split(heading, 1)[1].strip().split("\n\n", 1)[0]
    lines = [line for line in block.splitlines() if line.startswith("|")]
    split = [[c.strip() for c in line.strip("|").split("|")] for line in lines]
    header, body = split[0], split[2:]
    return [dict(zip(header, cells, strict=True)) for cells in body]


def test_report_numbers_equal_the_metrics_functions():
    specs = grid_specs(["convolution_sum", "preview_control"], grid={"shape": ["linear", "switch"]},
                       plan=SHORT)  # fmt: skip
    rows = [execute(s) for s in specs]
    md = report_markdown(rows)
    table = _table(md, "## Runs")
    assert len(table) == len(rows)
    for spec, cells in zip(specs, table, strict=True):
        plan = build_plan(spec)
        ref = zmp_reference(plan, spec.plan.dt, spec.plan.shape)
        traj = get_generator(spec.generator).generate(ref, LIPM(spec.plan.height()))
        s = summary(traj, include_params=False)
        assert cells["generator"] == spec.generator and cells["shape"] == spec.plan.shape
        for col in [
            "plan_zmp_error_rms_norm_m",
            "plan_zmp_error_max_norm_m",
            "plan_support_margin_min_m",
            "plan_com_speed_peak_m_s",
        ]:
            assert cells[MAIN_COLUMNS[col]] == format_value(s[col], 4), col
        jerk = max(s["plan_jerk_max_abs_x_m_s3"], s["plan_jerk_max_abs_y_m_s3"])
        assert cells[MAIN_COLUMNS["plan_jerk_max_abs_m_s3"]] == format_value(jerk, 4)
    # model mode: no measured columns, and the machine is named
    assert "meas ZMP" not in md.split("## The paper's claims")[0]
    assert "## Machine and versions" in md and "numpy" in md


def _row(gen, shape, jerk, meas=None, **kw):
    row = {
        "key": f"{gen}-{shape}-{jerk}",
        "generator": gen,
        "terrain": "flat",
        "mode": "model",
        "seed": 0,
        "shape": shape,
        "plan.max_jerk": 20.0,
        "status": "planned",
        "jerk_bound_m_s3": 20.0,
        "plan_jerk_max_abs_m_s3": jerk,
        "meas_jerk_max_abs_m_s3": meas,
    }
    row.update(kw)
    return row


def _claim(rows, name, scope):
    found = [c for c in claims(rows) if c["claim"].startswith(name) and c["scope"] == scope]
    assert len(found) == 1, found
    return found[0]


def test_jerk_bound_claim_counts_runs_over_the_bound():
    rows = [_row("a", "linear", 12.0), _row("b", "linear", 25.0),
            _row("b", "linear", 5.0, **{"plan.max_jerk": 30.0, "key": "b2"})]  # fmt: skip
    assert _claim(rows, "jerk bound holds (planned)", "a")["holds"] == "yes"
    c = _claim(rows, "jerk bound holds (planned)", "b")
    assert c["holds"] == "partly (1/2)" and "25 m/s^3" in c["evidence"]


def test_the_switch_is_not_held_to_the_bound():
    rows = [_row("a", "linear", 12.0), _row("a", "switch", 60.0)]
    assert _claim(rows, "jerk bound holds (planned)", "a")["holds"] == "yes"


def test_dsp_claim_pairs_linear_and_switch_runs_of_the_same_setting():
    rows = [
        _row("a", "linear", 10.0),
        _row("a", "switch", 40.0),
        _row("b", "linear", 10.0),
        _row("b", "switch", 8.0),
        _row("c", "linear", 10.0, **{"plan.max_jerk": 40.0}),  # no switch partner
    ]
    a = _claim(rows, "DSP design lowers jerk", "a")
    assert a["holds"] == "yes" and "4x" in a["evidence"]
    assert _claim(rows, "DSP design lowers jerk", "b")["holds"] == "no"
    assert not [c for c in claims(rows) if c["scope"] == "c" and c["claim"].startswith("DSP")]


def test_terrain_claim_lists_who_fell():
    rows = [
        _row("a", "linear", 5.0, mode="sim", status="walked", terrain="flat"),
        _row("b", "linear", 5.0, mode="sim", status="fell", time_of_fall_s=3.25, terrain="flat"),
    ]
    c = _claim(rows, "terrain is walked", "flat")
    assert c["holds"] == "partly (1/2)" and "b fell at 3.25 s" in c["evidence"]
    assert outcome(rows[1]) == "fell at 3.25 s"


def test_claims_without_evidence_say_not_applicable():
    rows = [_row("a", "linear", 5.0)]
    assert _claim(rows, "DSP design lowers jerk", "all")["holds"] == "n/a"
    assert _claim(rows, "terrain is walked", "all")["holds"] == "n/a"


@pytest.mark.slow
def test_sim_report_numbers_equal_the_walk_metrics():
    from analysis.runs import RunSpec
    from analysis.walk_metrics import walk_summary
    from zmpbench.sim import simulate_walk

    spec = RunSpec.make("convolution_sum", plan=SHORT, mode="sim")
    row = execute(spec)
    cells = _table(report_markdown([row]), "## Runs")[0]
    res = simulate_walk(build_plan(spec), "convolution_sum", generator_dt=SHORT.dt,
                        com_height=SHORT.height())  # fmt: skip
    w = walk_summary(res)
    for col in ("meas_jerk_max_abs_m_s3", "meas_zmp_error_rms_x_m", "meas_zmp_margin_min_ss_m"):
        assert cells[MAIN_COLUMNS[col]] == format_value(w[col], 4), col
    assert cells["steps"] == f"{w['steps_completed']} / {w['steps_planned']}"
