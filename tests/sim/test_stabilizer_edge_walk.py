"""``edge_damping`` on a paper terrain walk (slow): the slope up 10° walk that misses the jerk
target open loop (the committed terrain runs: 34.3 m/s^3, one foot rocking between its edges
after the crest) meets both targets of issue 13 with the stabilizer."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from analysis.terrain_walks import terrain_summary, terrain_walk
from zmpbench.sim.settings import WalkSettings
from zmpbench.terrain import get_terrain

pytestmark = pytest.mark.slow

RUNS = Path(__file__).resolve().parents[2] / "figures" / "terrain_runs.json"
SHARE_TARGET, JERK_TARGET = 0.995, 20.0  # issue 13, section 4


def test_edge_damping_meets_the_targets_where_open_loop_misses_them():
    runs = json.loads(RUNS.read_text())["runs"]
    open_loop = next(r for r in runs
                     if r["label"] == "slope_up 10°" and r["generator"] == "convolution_sum")  # fmt: skip
    assert open_loop["meas_jerk_max_abs_m_s3"] > JERK_TARGET  # the miss this law is for
    settings = WalkSettings().replace({"feedback.stabilizer": "edge_damping"})
    res = terrain_walk(get_terrain("slope_up", angle_deg=10.0), "convolution_sum",
                       settings=settings)  # fmt: skip
    s = terrain_summary(res)
    assert res.completed and not res.fell, s["fall_reason"]
    assert s["meas_zmp_inside_share_ss"] >= SHARE_TARGET
    assert s["meas_jerk_max_abs_m_s3"] <= JERK_TARGET
