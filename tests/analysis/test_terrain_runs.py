"""The terrain-runs table (analysis.terrain_runs): its run list and how it reports a walk."""

from __future__ import annotations

import pytest

from analysis.terrain_runs import RUNS, _result, to_markdown
from zmpbench.terrain import get_terrain


def test_every_run_is_a_valid_terrain_with_a_unique_label():
    """Each listed run builds (no TerrainError) and labels are unique (they key the table)."""
    labels = [label for label, _, _ in RUNS]
    assert len(set(labels)) == len(labels)
    for _, name, params in RUNS:
        assert get_terrain(name, **params).name == name


def _summary(**kw):
    base = {
        "generator": "convolution_sum", "label": "stairs_up 30/125 mm", "steps_completed": 11,
        "steps_planned": 11, "completed": True, "fell": False, "time_of_fall_s": None,
        "fall_reason": None, "meas_zmp_inside_share_ss": 0.99876,
        "meas_zmp_inside_share_ss_contact": 1.0, "meas_zmp_inside_share_ss_projected": None,
        "meas_jerk_max_abs_x_m_s3": 12.34, "meas_jerk_max_abs_y_m_s3": 5.0,
        "zmp_vertical_error_max_m": 0.00269, "zmp_vertical_error_rms_m": 0.0003, "wall_s": 21.4,
    }  # fmt: skip
    base.update(kw)
    return base


def test_an_ik_stop_is_shortened_to_the_leg_and_the_limit():
    """An IK stop names its time, the leg and the limit, without the 4x4 target matrix."""
    s = _summary(
        completed=False, time_of_fall_s=7.825,
        fall_reason="ik: R leg target position (0.1, -0.02, -0.18) m, rotation [[1, 0, 0], "
        "[0, 1, 0], [0, 0, 1]] is unreachable: rleg_ankle_roll: needs 24.083 deg outside "
        "[-24.0, 24.0] deg",
    )  # fmt: skip
    text = _result(s)
    assert text == (
        "stopped at t = 7.83 s: IK stop, R leg: rleg_ankle_roll: needs 24.083 deg outside "
        "[-24.0, 24.0] deg"
    )
    fell = _result(
        _summary(completed=False, fell=True, time_of_fall_s=3.2, fall_reason="pelvis low")
    )
    assert fell == "fell at t = 3.20 s: pelvis low"


def test_markdown_rows_show_percentages_and_millimetres():
    """One row per walk, shares in percent, a missing share as a dash, the ZMP shift in mm."""
    md = to_markdown([_summary(), _summary(generator="linear_mpc", steps_completed=4)])
    rows = md.strip().splitlines()[2:]
    assert len(rows) == 2
    assert "| 11 / 11 | completed | 99.88 / 100.00 / – |" in rows[0]
    assert "| 12.3 / 5.0 | 2.69 / 0.30 | 21 |" in rows[0]
    assert rows[1].startswith("| linear_mpc | stairs_up 30/125 mm | 4 / 11 |")


def test_an_old_summary_still_renders_with_a_deprecation_warning():
    """A summary of an older terrain_runs.json (old metric names) gives the same row."""
    from analysis.metric_defs import RENAMED

    new = _summary()
    back = {n: o for o, n in RENAMED["walk"].items()}
    old = {back.get(k, k): v for k, v in new.items()}
    assert "zmp_inside_fraction" in old and "time_of_fall" in old
    with pytest.warns(DeprecationWarning, match="zmp_inside_fraction -> meas_zmp_inside_share_ss"):
        assert to_markdown([old]) == to_markdown([new])


def test_a_generator_that_refuses_a_terrain_gets_a_row_saying_why():
    """herdt_mpc chooses footsteps on flat ground only: on the stairs its walk is a row that says
    it refused and why (the typed error's message), with no numbers, not an aborted table."""
    from analysis.terrain_runs import run_one

    s = run_one("stairs_up 30/125 mm", "stairs_up", {}, "herdt_mpc")
    assert set(s) == {"generator", "label", "refused", "wall_s"}
    assert "flat ground only" in s["refused"]
    row = to_markdown([s]).strip().splitlines()[2]
    assert row.startswith("| herdt_mpc | stairs_up 30/125 mm | – | refused: herdt_mpc.reference")
    assert _result(s).startswith("refused: ")
