"""Survival rate over seeded random disturbance sets (:class:`~.cells.RandomSets` documents the
distributions): one task per generator x mode x terrain x seed (:func:`run_random`), and their
summary over seeds (:func:`summarise`: mean, standard deviation, min and max of the rate).

Each walk of a seed restores the state saved just before its phase's onset (one snapshot per
phase of the middle swing, taken in time order on the unpushed walk) and runs the survival
window, as the bisections do (:mod:`analysis.robustness.walks`).
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from analysis.robustness.cells import STANDING, StudyConfig, cell_key
from zmpbench.sim.disturbances import PHASES


def draws(config: StudyConfig, seed: int, terrain: str) -> list[dict[str, Any]]:
    """The seed's pushes: impulse, direction, phase (the documented distributions)."""
    r = config.random
    rng = np.random.default_rng(seed)
    phases = (STANDING,) if terrain == STANDING else PHASES
    out = []
    for _ in range(r.walks):
        out.append({
            "impulse": float(rng.uniform(r.impulse_low, r.impulse_high)),
            "direction_deg": float(rng.uniform(0.0, 360.0)),
            "phase": phases[int(rng.integers(len(phases)))],
        })  # fmt: skip
    return out


def run_random(task: tuple[StudyConfig, dict[str, Any]]) -> list[dict]:
    """The row of one random task (an executor's task)."""
    from analysis.robustness.walks import GroupWalk

    config, item = task
    t0, c0 = time.perf_counter(), time.process_time()
    pushes = draws(config, item["seed"], item["terrain"])
    survived, falls, ik, other, walks = 0, 0, 0, 0, 0
    for phase in sorted({p["phase"] for p in pushes}, key=lambda p: (STANDING, *PHASES).index(p)):
        group = {k: item[k] for k in ("generator", "mode", "terrain")} | {"phase": phase}
        walk = GroupWalk(config, group)
        try:
            for p in (q for q in pushes if q["phase"] == phase):
                out = walk.outcome((walk.push(p["impulse"], p["direction_deg"]),))
                walks += 1
                kind = out.kind
                survived += kind == "ok"
                falls += kind == "fall"
                ik += kind == "ik"
                other += kind == "generator"
        finally:
            walk.close()
    return [{
        "key": cell_key(item), **item, "engine": config.engine, "walks": walks,
        "survived": survived, "falls": falls, "ik_stops": ik, "generator_stops": other,
        "survival_rate": survived / walks if walks else math.nan,
        "impulse_low": config.random.impulse_low, "impulse_high": config.random.impulse_high,
        "wall_s": round(time.perf_counter() - t0, 3),
        "cpu_s": round(time.process_time() - c0, 3),
    }]  # fmt: skip


def summarise(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per generator x mode x terrain: the survival rate's mean, standard deviation (n - 1),
    min and max over the seeds, and the seeds' count."""
    groups: dict[tuple, list[float]] = {}
    for r in rows:
        groups.setdefault((r["generator"], r["mode"], r["terrain"]), []).append(
            float(r["survival_rate"])
        )
    out = []
    for (g, m, t), rates in groups.items():
        out.append({
            "generator": g, "mode": m, "terrain": t, "seeds": len(rates),
            "rate_mean": statistics.fmean(rates),
            "rate_std": statistics.stdev(rates) if len(rates) > 1 else 0.0,
            "rate_min": min(rates), "rate_max": max(rates),
        })  # fmt: skip
    return out
