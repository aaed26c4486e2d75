"""The study's walks (slow): the CI preset's bisection, from a saved state, agrees with walks
simulated from the start; the standing bound is the robot's."""

from __future__ import annotations

import pytest

from analysis.robustness.cells import preset
from analysis.robustness.runner import run_study
from analysis.robustness.walks import GroupWalk, plan_of, walk_settings
from analysis.sweep_executors import SerialExecutor
from zmpbench.robots import get_robot
from zmpbench.sim import simulate_walk
from zmpbench.sim.disturbances import standing_push_bound


@pytest.mark.slow
def test_ci_preset_cell_agrees_with_walks_from_the_start(tmp_path):
    config = preset("ci", directions=(0.0,), bracket=(0.5, 4.5), abs_tol=0.5)
    out = run_study(config, tmp_path, SerialExecutor(), progress=False, report=False)
    (row,) = out.bisection
    assert row["status"] == "bracketed" and row["unpushed"] == "ok"
    assert row["upper_ns"] - row["impulse_ns"] <= max(0.05 * row["impulse_ns"], 0.5) + 1e-12
    assert row["bound_ns"] == pytest.approx(standing_push_bound(get_robot("hoap2"), 0.0))
    # the survived and the failed impulse, simulated from the start without a snapshot
    group = {k: row[k] for k in ("generator", "mode", "terrain", "phase")}
    walk = GroupWalk(config, group)
    try:
        pushes = {j: walk.push(j, 0.0) for j in (row["impulse_ns"], row["upper_ns"])}
        end = walk.window_end
    finally:
        walk.close()
    plan, _ = plan_of(config, "standing")
    base = walk_settings(config, row["mode"]).replace({"timing.max_time": end})
    kept = simulate_walk(plan, row["generator"], settings=base.replace(
        {"disturbances.pushes": (pushes[row["impulse_ns"]],)}))  # fmt: skip
    lost = simulate_walk(plan, row["generator"], settings=base.replace(
        {"disturbances.pushes": (pushes[row["upper_ns"]],)}))  # fmt: skip
    assert kept.fall_reason is None
    assert lost.fell
