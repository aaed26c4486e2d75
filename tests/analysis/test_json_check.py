"""Committed against regenerated JSON (analysis.json_check) and the terrain runs' --check."""

from __future__ import annotations

import copy

import pytest

from analysis.json_check import TIMING_KEYS, TOLERANCE, differences, numbers_equal, report
from analysis.terrain_runs import DEFAULT_GENERATORS, check

DOC = {
    "figure": "fig9",
    "generator": "convolution_sum",
    "zmp_error_rms_x_m": 0.0065644,
    "jerk_bound": 20.0,
    "steps_completed": 11,
    "claims": {"jerk_within_bound": True},
    "wall_time_s": 21.1,
    "real_time_factor": 0.88,
    "walks": {"stairs_up": {"distance_m": 1.088, "wall_time_s": 21.0, "footsteps": [[0.0, 0.0]]}},
    "series": {"com_m": [0.0, 0.1, 0.2]},
}


def _changed(path, value, doc=DOC):
    out = copy.deepcopy(doc)
    *head, last = path
    d = out
    for k in head:
        d = d[k]
    d[last] = value
    return out


def test_a_number_changed_beyond_the_tolerance_is_reported_by_its_key():
    diffs = differences(DOC, _changed(["zmp_error_rms_x_m"], 0.0065613))
    assert len(diffs) == 1 and diffs[0].startswith("zmp_error_rms_x_m: committed 0.0065644")
    nested = differences(DOC, _changed(["walks", "stairs_up", "footsteps"], [[0.0, 1e-6]]))
    assert nested == [
        "walks.stairs_up.footsteps[0][1]: committed 0.0, now 1e-06 (difference 1e-06)"
    ]
    assert differences(DOC, _changed(["series", "com_m"], [0.0, 0.1, 0.2 + 1e-8]))
    assert "1 value(s) differ" in report("fig9", diffs)


def test_timing_fields_are_ignored_and_equal_numbers_pass():
    timing = _changed(["walks", "stairs_up", "wall_time_s"], 99.0, _changed(["wall_time_s"], 5.0))
    timing["machine"] = {"CPU": "another"}
    del timing["real_time_factor"]
    assert differences(DOC, timing) == []
    assert {"wall_time_s", "real_time_factor", "wall_s", "machine"} <= TIMING_KEYS
    assert differences(DOC, _changed(["zmp_error_rms_x_m"], 0.0065644 + 1e-12)) == []
    assert differences(DOC, _changed(["jerk_bound"], 20.0 * (1 + 0.5e-9))) == []
    assert differences(DOC, copy.deepcopy(DOC), tol=0.0) == []
    assert report("fig9", []) == "fig9: equal"


@pytest.mark.parametrize(
    ("actual", "expected"),
    [
        (_changed(["claims", "jerk_within_bound"], False), "claims.jerk_within_bound: committed"),
        (_changed(["steps_completed"], True), "steps_completed: committed 11, now True"),
        (_changed(["generator"], "linear_mpc"), "generator: committed 'convolution_sum'"),
        (_changed(["series", "com_m"], [0.0, 0.1]), "series.com_m: committed 3 items, now 2"),
        (
            {k: v for k, v in DOC.items() if k != "jerk_bound"},
            "jerk_bound: committed 20.0, missing",
        ),
        (dict(DOC, extra=1), "extra: not committed, now 1"),
        (_changed(["zmp_error_rms_x_m"], None), "zmp_error_rms_x_m: committed 0.0065644, now None"),
    ],
)
def test_other_values_keys_and_lengths_must_match(actual, expected):
    diffs = differences(DOC, actual)
    assert len(diffs) == 1 and diffs[0].startswith(expected), diffs


def test_the_tolerance_is_absolute_below_one_and_relative_above():
    assert numbers_equal(1e-7, 1e-7 + 0.9e-9) and not numbers_equal(1e-7, 1e-7 + 1.1e-9)
    assert numbers_equal(1000.0, 1000.0 + 0.9e-6) and not numbers_equal(1000.0, 1000.0 + 1.1e-6)
    assert not numbers_equal(0.0, 1e-12, tol=0.0) and TOLERANCE == 1e-9
    assert numbers_equal(float("nan"), float("nan")) and not numbers_equal(float("inf"), 1e300)


def _run(generator="convolution_sum", label="flat", **kw):
    return {"generator": generator, "label": label, "distance_m": 1.0, "wall_s": 20.0, **kw}


def test_terrain_runs_check_matches_runs_and_ignores_wall_time():
    committed = {"machine": {}, "workers": 2, "wall_s": 400.0,
                 "runs": [_run(), _run(label="stairs_up 30/125 mm")]}  # fmt: skip
    assert check([_run(wall_s=31.0)], committed, complete=False) == []
    diffs = check([_run(distance_m=1.001)], committed, complete=False)
    assert diffs == [
        "[convolution_sum / flat].distance_m: committed 1.0, now 1.001 (difference 0.001)"
    ]
    assert check([_run(), _run(label="stairs_up 30/125 mm")], committed, complete=True) == []
    missing = check([_run()], committed, complete=True)
    assert missing == ["[convolution_sum / stairs_up 30/125 mm]: committed, not run any more"]
    assert check([_run("linear_mpc")], committed, False) == ["[linear_mpc / flat]: not committed"]
    assert "convolution_sum" in DEFAULT_GENERATORS
