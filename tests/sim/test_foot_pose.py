"""``FeetPlanning.foot_pose_at`` (the estimator's one sole at one time) against
``feet_poses`` of that one time: the same pose bit for bit on flat ground and on the terrains
whose swings use every rule (travel windows, heel-off, toe-down pitch)."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench.sim import paper_plan
from zmpbench.sim.controller import WalkingController
from zmpbench.sim.settings import WalkSettings


def _check(ctrl: WalkingController, step: float) -> None:
    ts = np.arange(-0.01, float(ctrl.phase_times[-1]) + 0.3, step)
    for t in ts:
        ref = ctrl.feet_poses(np.array([float(t)]))
        for foot in ("left", "right"):
            pos, rot = ctrl.foot_pose_at(foot, float(t))
            assert pos.shape == (1, 3) and rot.shape == (1, 3, 3)
            assert pos.tobytes() == ref[foot][0].tobytes(), (foot, t)
            assert rot.tobytes() == ref[foot][1].tobytes(), (foot, t)
        sole = ctrl.sole_pose("left", float(t))
        assert sole[:3, 3].tobytes() == ref["left"][0][0].tobytes()


def test_flat_walk() -> None:
    _check(WalkingController(paper_plan(n_steps=3), "convolution_sum", settings=WalkSettings()),
           0.0037)  # fmt: skip


@pytest.mark.parametrize("name", ["stairs_up", "slope_down"])
def test_terrain_walk(name: str) -> None:
    from zmpbench.terrain import get_terrain
    from zmpbench.terrain.footsteps import terrain_plan

    terrain = get_terrain(name)
    ctrl = WalkingController(
        terrain_plan(terrain), "convolution_sum", settings=WalkSettings(), terrain=terrain
    )
    assert any(ctrl.is_swing_up(j) for j in range(ctrl.plan.n_swings)) == (name == "stairs_up")
    _check(ctrl, 0.0113)
