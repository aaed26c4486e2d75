"""One short walk per terrain with the convolution sum on the HOAP-2, on every engine (slow).

Each walk is cut short (a short feature close to the start, the walk ending past it) to stay
near 10-20 s of wall time. Every paper terrain must be walked without a fall or an IK stop, with
the measured ZMP inside the support sole while the swing foot is unloaded; a rough terrain past
the model's reach (15 mm tiles) must stop on the stated IK limit, not fall.
"""

from __future__ import annotations

import numpy as np
import pytest

from analysis.terrain_walks import terrain_summary, terrain_walk
from zmpbench.sim.settings import ENGINES
from zmpbench.terrain import get_terrain

pytestmark = pytest.mark.slow

WALKABLE = [
    ("flat", {}, 4),
    ("slope_up", {"angle_deg": 15.0, "start": 0.15, "length": 0.3}, None),
    ("slope_down", {"angle_deg": 15.0, "start": 0.15, "length": 0.3}, None),
    ("slope_transition", {"lengths": (0.15, 0.15, 0.15), "start": 0.15}, None),
    ("stairs_up", {"n_steps": 3, "start": 0.15}, None),
    ("stairs_down", {"n_steps": 3, "start": 0.15}, None),
    ("rough", {"max_height": 0.005, "n_tiles": 3, "start": 0.15}, None),
]


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize(("name", "params", "n"), WALKABLE, ids=[w[0] for w in WALKABLE])
def test_short_walk_completes(name, params, n, engine):
    """The walk completes, the pelvis stays up, the ZMP stays in the sole with the swing foot
    unloaded, and the CoM climbs or descends with the terrain (within 15 mm at the end)."""
    t = get_terrain(name, **params)
    res = terrain_walk(t, "convolution_sum", n_steps=n, engine=engine)
    s = terrain_summary(res)
    assert res.completed and not res.fell, s["fall_reason"]
    assert s["meas_zmp_inside_share_ss_contact"] == 1.0
    assert s["meas_zmp_inside_share_ss"] > 0.98
    last = res.plan.footsteps[-1].position
    assert res.com[-1, 2] - last[2] == pytest.approx(res.com[0, 2], abs=0.015)
    assert s["zmp_vertical_error_max_m"] < 0.01


def test_rough_terrain_past_the_reach_stops_on_the_limit():
    """15 mm rough tiles (seed 0) stop on an IK limit of the legs (reported, no fall) before the
    walk's end: the method's reach on this model ends below 15 mm (docs/terrain.md)."""
    t = get_terrain("rough", max_height=0.015, seed=0)
    res = terrain_walk(t, "convolution_sum")
    assert not res.fell and not res.completed
    assert res.fall_reason.startswith("ik:") and "unreachable" in res.fall_reason
    assert np.all(np.isfinite(res.com))
