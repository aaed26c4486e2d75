"""Walking across a terrain: plan, simulate, summarise (used by Figs. 10-11, the docs' table and
the slow tests). It lives in ``analysis`` (it was ``zmpbench.terrain.walks``) because the summary
is analysis: the core package imports nothing from ``analysis``.

:func:`terrain_walk` plans footsteps on the terrain (:func:`~zmpbench.terrain.footsteps.terrain_plan`,
the paper's timing) and runs :func:`zmpbench.sim.simulate_walk` on it; :func:`terrain_summary` gives
the keys of the fig8/fig9 JSON (:func:`analysis.walk_metrics.walk_summary`) plus ``terrain``,
``terrain_params`` and the terrain's own measurements:

* ``zmp_vertical_error_max_m`` / ``_rms_m``: the largest and RMS ZMP shift the planned CoM's
  vertical motion causes (full point-mass formula against the LIPM,
  :meth:`~zmpbench.sim.controller.WalkingController.vertical_zmp_error`), over the walk;
* ``zmp_inside_fraction_projected``: like ``zmp_inside_fraction`` but against each support sole's
  true horizontal footprint (on a slope the sole's projection is ``cos(slope)`` shorter than the
  plan's flat rectangle, which the core's support polygons use).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from analysis.jsonio import plain
from analysis.walk_metrics import reference_rows, single_support, walk_summary
from zmpbench.plan import Footstep
from zmpbench.sim import WalkResult, simulate_walk
from zmpbench.terrain.base import Terrain
from zmpbench.terrain.footsteps import terrain_plan


def terrain_walk(
    terrain: Terrain,
    generator: str = "convolution_sum",
    generator_params: Mapping[str, Any] | None = None,
    *,
    footsteps: Sequence[Footstep] | None = None,
    n_steps: int | None = None,
    max_time: float | None = None,
    **sim,
) -> WalkResult:
    """Simulate ``generator`` walking straight across ``terrain`` (module docstring).

    ``footsteps`` replaces the planner's; ``sim`` goes to :func:`zmpbench.sim.simulate_walk`.
    """
    plan = terrain_plan(terrain, footsteps, n_steps=n_steps)
    return simulate_walk(
        plan, generator, generator_params, terrain=terrain, max_time=max_time, **sim
    )


def projected_inside_fraction(result: WalkResult) -> float:
    """Share of single-support samples with the sensor ZMP inside the support sole's horizontal
    footprint (the tilted sole's corners projected on the ground), in [0, 1]; NaN if none."""
    from zmpbench.frames import foot_frame

    ss = single_support(result)
    if not np.any(ss):
        return math.nan
    ref = result.reference_fine
    rows = reference_rows(result)
    fs = result.plan.footsteps
    shape = result.plan.foot_shape
    hl, hw = shape.length / 2.0, shape.width / 2.0
    corners = np.array([[hl, -hw, 0.0], [hl, hw, 0.0], [-hl, hw, 0.0], [-hl, -hw, 0.0]])
    inside = np.zeros(len(result), dtype=bool)
    swing = ref.swing_index[rows]
    for j in np.unique(swing[ss]):
        if not 0 <= j < result.plan.n_swings:
            continue
        poly = foot_frame(fs[j + 1]).to_world(corners)[:, :2]
        m = ss & (swing == j)
        z = result.zmp[m]
        ok = np.all(np.isfinite(z), axis=1)
        edge = np.roll(poly, -1, axis=0) - poly
        rel = z[:, None, :] - poly[None, :, :]
        cross = edge[None, :, 0] * rel[..., 1] - edge[None, :, 1] * rel[..., 0]
        inside[np.flatnonzero(m)] = ok & np.all(cross >= 0.0, axis=1)
    return float(np.mean(inside[ss]))


def terrain_summary(result: WalkResult, controller_info: bool = True) -> dict[str, Any]:
    """fig8/fig9 JSON keys plus the terrain's (module docstring)."""
    s = walk_summary(result)
    terrain = result.terrain
    s["terrain"] = terrain.name if terrain is not None else "flat"
    s["terrain_params"] = dict(terrain.params) if terrain is not None else {}
    ve = result.vertical_zmp_error
    if ve is not None and len(ve):
        mag = np.linalg.norm(ve, axis=1)
        s["zmp_vertical_error_max_m"] = float(mag.max())
        s["zmp_vertical_error_rms_m"] = float(np.sqrt(np.mean(mag**2)))
    s["zmp_inside_fraction_projected"] = plain(projected_inside_fraction(result))
    s["footsteps_xz_m"] = [
        [round(f.position[0], 4), round(f.position[2], 4)] for f in result.plan.footsteps
    ]
    return {k: plain(v) for k, v in s.items()}
