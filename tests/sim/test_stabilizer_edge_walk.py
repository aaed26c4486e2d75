"""``edge_damping`` on a paper terrain walk (slow): the committed terrain runs' open-loop walk
with the largest measured jerk, which misses issue 13's jerk target (on the default contact:
``linear_mpc`` on the slope transition, 26.9 m/s^3), meets both targets with the stabilizer."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from analysis.terrain_runs import RUNS
from analysis.terrain_walks import terrain_summary, terrain_walk
from zmpbench.sim.settings import WalkSettings
from zmpbench.terrain import get_terrain

pytestmark = pytest.mark.slow

COMMITTED = Path(__file__).resolve().parents[2] / "figures" / "terrain_runs.json"
SHARE_TARGET, JERK_TARGET = 0.995, 20.0  # issue 13, section 4


def test_edge_damping_meets_the_targets_where_open_loop_misses_them():
    terrains = {label: (name, params) for label, name, params in RUNS if name != "rough"}
    runs = [r for r in json.loads(COMMITTED.read_text())["runs"] if r["label"] in terrains]
    open_loop = max(runs, key=lambda r: r["meas_jerk_max_abs_m_s3"])
    assert open_loop["meas_jerk_max_abs_m_s3"] > JERK_TARGET  # the miss this law is for
    name, params = terrains[open_loop["label"]]
    settings = WalkSettings().replace({"feedback.stabilizer": "edge_damping"})
    res = terrain_walk(get_terrain(name, **params), open_loop["generator"], settings=settings)
    s = terrain_summary(res)
    assert res.completed and not res.fell, s["fall_reason"]
    assert s["meas_zmp_inside_share_ss"] >= SHARE_TARGET
    assert s["meas_jerk_max_abs_m_s3"] <= JERK_TARGET
