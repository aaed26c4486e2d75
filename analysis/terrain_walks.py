"""Walking across a terrain: plan, simulate, summarise (used by Figs. 10-11, the docs' table and
the slow tests). It lives in ``analysis`` (it was ``zmpbench.terrain.walks``) because the summary
is analysis: the core package imports nothing from ``analysis``.

:func:`terrain_walk` plans footsteps on the terrain (:func:`~zmpbench.terrain.footsteps.terrain_plan`,
the paper's timing) and runs :func:`zmpbench.sim.simulate_walk` on it; :func:`terrain_summary` gives
the keys of the fig8/fig9 JSON (:func:`analysis.walk_metrics.walk_summary`, which holds the
terrain's measurements too: ``zmp_vertical_error_max_m`` / ``_rms_m``, the ZMP shift the planned
CoM's vertical motion causes, and ``meas_zmp_inside_share_ss_projected``, the ZMP share against
each sole's true horizontal footprint; :mod:`analysis.metric_defs`) plus ``terrain``,
``terrain_params`` and ``footsteps_xz_m``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from analysis.walk_metrics import walk_summary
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


def terrain_summary(result: WalkResult, controller_info: bool = True) -> dict[str, Any]:
    """fig8/fig9 JSON keys plus the terrain's (module docstring)."""
    s = walk_summary(result)
    terrain = result.terrain
    s["terrain"] = terrain.name if terrain is not None else "flat"
    s["terrain_params"] = dict(terrain.params) if terrain is not None else {}
    s["footsteps_xz_m"] = [
        [round(f.position[0], 4), round(f.position[2], 4)] for f in result.plan.footsteps
    ]
    return s
