"""The metric registry: each metric once, every summary, table and view built from it, old names
read with a warning, unknown names refused."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from analysis import metric_defs as md
from analysis.cli import load_params_file, main
from analysis.compare import TABLE_COLUMNS, compare_generators
from analysis.metric_defs import (
    METRICS,
    MODEL_INFO,
    RENAMED,
    SOURCES,
    UNITS,
    VIEWS,
    WALK_INFO,
    Metric,
    UnknownMetricError,
    canonical_name,
    names,
    report_metrics,
    select,
    upgrade_keys,
)
from analysis.metrics import summary
from analysis.runs import TIMING_COLUMNS, PlanSettings, RunSpec, execute
from analysis.walk_metrics import walk_summary
from zmpbench import LIPM, FootstepPlan, ValidationError, get_generator, zmp_reference
from zmpbench.reference import SINGLE_SUPPORT
from zmpbench.sim.settings import WalkSettings

PLAN = FootstepPlan.straight_walk(2, 0.1, 0.078, 1.0, 0.2)
SHORT = PlanSettings(n_steps=1, initial_rest=0.5, final_rest=0.5)


def _traj():
    return get_generator("convolution_sum").generate(zmp_reference(PLAN, 0.02), LIPM(0.25))


class _Walk:
    """A stand-in for a WalkResult built from a model trajectory (no simulation): the 'measured'
    ZMP and CoM are the planned ones, both feet loaded."""

    def __init__(self, traj):
        n = len(traj)
        self.trajectory = traj
        self.reference_fine = traj.reference
        self.plan = traj.reference.plan
        self.times = traj.times
        self.zmp = traj.zmp.copy()
        self.zmp[np.flatnonzero(traj.reference.phase == SINGLE_SUPPORT)[5]] = np.nan  # no contact
        self.com = np.column_stack([traj.com, np.full(n, 0.25)])
        self.com_target = self.com + 0.001
        self.contact = np.ones((n, 2), dtype=bool)
        self.physics_dt = self.generator_dt = self.ik_dt = traj.dt
        self.generator = traj.generator
        self.fell, self.completed, self.time_of_fall, self.fall_reason = False, True, None, None
        self.steps_completed = self.plan.n_swings
        self.distance_m = 0.2
        self.duration = float(traj.times[-1])
        self.wall_time_s = 1.0
        self.real_time_factor = self.duration
        self.com_height = 0.25
        self.swing_height = 0.02
        self.vertical_zmp_error = np.zeros((n, 2))
        self.terrain = None
        self.settings = WalkSettings()
        self.versions = {"zmpbench": "test"}

    def __len__(self):
        return len(self.times)


def test_every_metric_has_a_unique_name_a_unit_and_a_description():
    assert len(METRICS) == len(set(METRICS)) and len(METRICS) > 40
    for name, m in METRICS.items():
        assert m.name == name
        assert m.unit in UNITS and name.endswith(UNITS[m.unit]), name
        assert m.source in SOURCES and m.views <= set(VIEWS), name
        assert m.description.strip().endswith("."), name
        assert m.label and m.header.startswith(m.label) and callable(m.compute)
    assert set(names()) == set(METRICS)
    with pytest.raises(ValidationError, match="registered once"):
        md._registry([METRICS["fell"], METRICS["fell"]])
    with pytest.raises(ValidationError, match="ending in '_m'"):
        Metric("margin", "m", "model", "A margin.", lambda m: 0.0)
    with pytest.raises(ValidationError, match="unit"):
        Metric("margin_m", "metres", "model", "A margin.", lambda m: 0.0)


def test_model_summary_keys_are_the_registry_names():
    s = summary(_traj(), include_params=False)
    assert list(s) == [*MODEL_INFO, *names("model")]
    with_params = summary(_traj())
    assert {k for k in with_params if not k.startswith("param.")} == set(s)


def test_walk_summary_keys_are_the_registry_names():
    walk = _Walk(_traj())
    w = walk_summary(walk)
    metric_keys = [k for k in w if k not in WALK_INFO]
    assert metric_keys == names(("walk", "model"))
    assert set(w) == set(WALK_INFO) | set(metric_keys)
    # the walk's plan metrics are the model summary of its trajectory
    s = summary(walk.trajectory, include_params=False)
    assert all(w[n] == s[n] for n in names("model") if not METRICS[n].timing)
    # a sample without contact counts as outside the sole; the 1 mm CoM offset is measured
    assert 0.0 < w["meas_zmp_inside_share_ss"] < 1.0
    assert w["meas_com_error_max_x_m"] == pytest.approx(0.001)
    assert w["claims"]["zmp_inside_in_single_support"] is False


def test_run_rows_hold_every_metric_once_and_timing_comes_from_the_registry():
    row = execute(RunSpec.make("convolution_sum", plan=SHORT))
    assert set(names()) <= set(row)
    assert all(row[n] is None for n in names("walk"))
    assert set(TIMING_COLUMNS) == {n for n, m in METRICS.items() if m.timing}
    from analysis.sweep import table_columns

    cols = table_columns([row, execute(RunSpec.make("preview_control", plan=SHORT))])
    assert len(cols) == len(set(cols))


def test_views_come_from_the_registry():
    from analysis.plots import METRICS as PANELS
    from analysis.report import MAIN_COLUMNS

    assert TABLE_COLUMNS == ("generator", "online", *names(view="compare"))
    assert [c for c in MAIN_COLUMNS if c in METRICS] == names(view="report")
    assert MAIN_COLUMNS["plan_jerk_max_abs_m_s3"] == "plan max abs jerk [m/s^3]"
    assert list(PANELS) == names(view="panels")
    for cols in (TABLE_COLUMNS, list(MAIN_COLUMNS), list(PANELS)):
        assert len(cols) == len(set(cols))
    rows = compare_generators(PLAN, LIPM(0.25), 0.05, generators=["convolution_sum"])
    assert set(TABLE_COLUMNS) <= set(rows[0])


def test_renamed_names_point_to_registered_metrics():
    for kind, table in RENAMED.items():
        for old, new in table.items():
            assert old not in METRICS, old
            assert new in METRICS or new in WALK_INFO, (kind, old, new)


def test_an_old_name_maps_to_the_new_one_with_a_deprecation_warning():
    with pytest.warns(DeprecationWarning, match="'zmp_inside_fraction'.*meas_zmp_inside_share_ss"):
        assert canonical_name("zmp_inside_fraction") == "meas_zmp_inside_share_ss"
    with pytest.warns(DeprecationWarning):
        assert canonical_name("zmp_error_rms_x_m", "walk") == "meas_zmp_error_rms_x_m"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a current name warns nothing
        assert canonical_name("meas_zmp_inside_share_ss") == "meas_zmp_inside_share_ss"


def test_an_old_name_of_two_metrics_needs_its_kind():
    with pytest.raises(ValidationError, match="meas_zmp_error_rms_x_m.*plan_zmp_error_rms_x_m"):
        canonical_name("zmp_error_rms_x_m")


def test_an_unknown_metric_is_a_typed_error_naming_it_and_the_accepted_names():
    with pytest.raises(UnknownMetricError) as info:
        select("plan_jerk_max_abs_m_s3,jerk_maximum")
    err = info.value
    assert err.name == "jerk_maximum" and err.known == list(METRICS)
    assert "unknown metric 'jerk_maximum'" in str(err) and "meas_zmp_inside_share_ss" in str(err)
    assert isinstance(err, KeyError)
    with pytest.raises(ValidationError, match="one or more"):
        select(" , ")


def test_an_old_metric_name_in_a_parameter_file(tmp_path):
    """``[report] metrics`` of a parameter file: old names read as the new ones, with a
    DeprecationWarning; the report shows the new one."""
    path = tmp_path / "p.toml"
    path.write_text('[report]\nmetrics = ["zmp_inside_fraction", "com_final_offset_m"]\n')
    with pytest.warns(DeprecationWarning) as record:
        chosen = report_metrics(load_params_file(path)["report"])
    assert chosen == ["meas_zmp_inside_share_ss", "plan_com_final_offset_m"]
    text = [str(w.message) for w in record]
    assert len(text) == 2 and "'zmp_inside_fraction' is an old name of" in text[0]
    out = tmp_path / "run"
    argv = ["run", "convolution_sum", "--mode", "model", "--params-file", str(path),
            "--out", str(out), "--quiet", "--no-plots", "--steps", "1"]  # fmt: skip
    with pytest.warns(DeprecationWarning) as record:
        assert main(argv) == 0
    assert any("com_final_offset_m" in str(w.message) for w in record)
    report = (out / "report.md").read_text()
    assert "plan CoM final offset [m]" in report and "plan ZMP err RMS" not in report


def test_an_unknown_metric_on_the_command_line_exits_2(tmp_path, capsys):
    argv = ["run", "convolution_sum", "--mode", "model", "--metrics", "nope",
            "--out", str(tmp_path), "--quiet"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "unknown metric 'nope'" in err and "plan_jerk_max_abs_m_s3" in err
    bad = tmp_path / "p.toml"
    bad.write_text("[report]\ncolumns = ['x']\n")
    assert main(["run", "convolution_sum", "--mode", "model", "--params-file", str(bad)]) == 2
    assert "metrics = [names]" in capsys.readouterr().err


def test_upgrade_keys_of_an_old_summary():
    with pytest.warns(DeprecationWarning, match="max_abs_jerk -> meas_jerk_max_abs_m_s3"):
        new = upgrade_keys({"max_abs_jerk": 12.0, "fell": False, "jerk_bound": 20.0}, "walk")
    assert new == {"meas_jerk_max_abs_m_s3": 12.0, "fell": False, "jerk_bound_m_s3": 20.0}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert upgrade_keys({"plan_dsp_max_s": 0.2}, "model") == {"plan_dsp_max_s": 0.2}
    with pytest.raises(ValidationError, match="kind"):
        upgrade_keys({}, "moon")


def test_each_metric_formats_its_cells():
    m = METRICS["plan_jerk_max_abs_m_s3"]
    assert m.format(12.345678) == "12.35" and m.format(None) == ""
    assert METRICS["real_time_factor"].header == "real-time factor"
