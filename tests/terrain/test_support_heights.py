"""ZmpReference.support_heights: the ground under the reference ZMP, for generators that plan the
CoM height."""

import numpy as np
import pytest

from zmpbench import FootstepPlan, zmp_reference
from zmpbench.reference import SINGLE_SUPPORT
from zmpbench.terrain import get_terrain
from zmpbench.terrain.footsteps import terrain_plan


@pytest.mark.parametrize(
    ("name", "params"),
    [("stairs_up", {"n_steps": 3}), ("stairs_down", {"n_steps": 3}),
     ("slope_up", {"angle_deg": 10.0}), ("slope_transition", {})],
)  # fmt: skip
def test_support_heights_are_the_terrain_under_the_zmp_in_single_support(name, params):
    terrain = get_terrain(name, **params)
    ref = zmp_reference(terrain_plan(terrain), 0.05)
    h = ref.support_heights
    ground = np.array([float(terrain.height(x, y)) for x, y in ref.zmp])
    ss = ref.phase == SINGLE_SUPPORT
    np.testing.assert_allclose(h[ss], ground[ss], atol=1e-9)
    # the walk only climbs (or only descends): so does the height, between the feet too
    direction = -1.0 if name.endswith("down") else 1.0
    assert np.all(direction * np.diff(h) >= -1e-12)
    assert direction * (h[-1] - h[0]) > 0.02


def test_support_heights_are_zero_on_flat_ground_and_for_samples():
    plan = FootstepPlan.straight_walk(3, 0.1, 0.078, 1.0)
    assert not np.any(zmp_reference(plan, 0.05).support_heights)
    from zmpbench import ZmpReference

    assert not np.any(ZmpReference.from_samples(np.zeros(5), 0.1).support_heights)
