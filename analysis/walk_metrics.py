"""Metrics of a simulated walk, from the signals measured every physics step (a WalkResult).

What the seed paper claims of its simulated walk (Sec. IV, Figs. 8-9), and how it is judged here:

* the robot walks at least 10 steps without falling: ``not fell``, the plan walked to its end,
  ``steps_completed >= 10``;
* the measured ZMP stays inside the support polygon in single support:
  :func:`zmp_inside_fraction` = share of single-support samples whose sensor ZMP is inside the
  *planned* support sole (the paper's bounds come from the foot size at the planned footsteps);
  a sample without any loaded sensor counts as outside;
* the measured CoM jerk stays within 20 m/s^3: :func:`measured_jerk` (the filter is stated, see
  :mod:`zmpbench.sim.signals`) against the bound, per axis, over the whole walk.

The functions take the result's arrays; the single-support phase and the polygons come from the
plan's ZMP reference sampled at the physics rate (``WalkResult.reference_fine``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from analysis.jsonio import plain
from analysis.metrics import support_margins, tracking_error
from zmpbench.reference import SINGLE_SUPPORT
from zmpbench.sim.signals import JerkFilter
from zmpbench.sim.walk import WalkResult

#: The paper's jerk bound [m/s^3] (Sec. II-C, Fig. 9).
JERK_BOUND = 20.0
#: The paper's walk length claim [steps] (Sec. IV).
MIN_STEPS = 10


def reference_rows(result: WalkResult) -> np.ndarray:
    """Index of each recorded sample in ``result.reference_fine`` (nearest reference time)."""
    ref = result.reference_fine
    k = np.rint(result.times / ref.dt).astype(np.int64)
    return np.clip(k, 0, len(ref) - 1)


def single_support(result: WalkResult) -> np.ndarray:
    """Per recorded sample, whether the plan is in single support, (n,) bool."""
    return result.reference_fine.phase[reference_rows(result)] == SINGLE_SUPPORT


def reference_zmp(result: WalkResult) -> np.ndarray:
    """The reference ZMP at the recorded samples, (n, 2) [m]."""
    return result.reference_fine.zmp[reference_rows(result)]


def zmp_margins(result: WalkResult) -> np.ndarray:
    """Signed distance of the sensor ZMP to the planned support polygon's edges, (n,) [m].

    Positive inside (:func:`zmpbench.polygon_margin`); ``-inf`` where no sensor is loaded.
    """
    ref = result.reference_fine
    rows = reference_rows(result)
    z = result.zmp
    ok = np.all(np.isfinite(z), axis=1)
    out = np.full(len(result), -np.inf)
    if np.any(ok):
        out[ok] = support_margins(z[ok], ref.polygons, ref.support_index[rows][ok])
    return out


def zmp_inside_fraction(result: WalkResult) -> float:
    """Share of single-support samples with the sensor ZMP inside the support sole, in [0, 1].

    NaN if the walk recorded no single-support sample.
    """
    ss = single_support(result)
    if not np.any(ss):
        return math.nan
    return float(np.mean(zmp_margins(result)[ss] >= 0.0))


def zmp_inside_fraction_contact_ss(result: WalkResult) -> float:
    """Like :func:`zmp_inside_fraction`, over the planned single support *and* only the support
    foot loaded: excludes the few ms where the swing foot has already touched down (early) or not
    yet lifted off, when the robot is in fact in double support. NaN if no such sample.
    """
    ss = single_support(result)
    ref = result.reference_fine
    rows = reference_rows(result)
    # the swing foot of the planned SSP: the foot of footsteps[swing_index + 2]
    feet = [f.foot for f in result.plan.footsteps]
    j = ref.swing_index[rows]
    swing_col = np.array(
        [1 if (0 <= k < len(feet) - 2 and feet[k + 2] == "right") else 0 for k in j], dtype=int
    )
    swing_loaded = result.contact[np.arange(len(result)), swing_col]
    mask = ss & ~swing_loaded
    if not np.any(mask):
        return math.nan
    return float(np.mean(zmp_margins(result)[mask] >= 0.0))


def measured_jerk(result: WalkResult, jerk_filter: JerkFilter | None = None) -> np.ndarray:
    """Jerk of the measured CoM in x and y, (n, 2) [m/s^3]; NaN if the walk is too short."""
    jf = jerk_filter or JerkFilter()
    try:
        return jf.jerk(result.com[:, :2], result.physics_dt)
    except ValueError:
        return np.full((len(result), 2), np.nan)


def zmp_tracking(result: WalkResult) -> dict[str, float]:
    """Sensor ZMP against the reference, over the samples with contact [m] (RMS and max per axis)."""
    z = result.zmp
    ok = np.all(np.isfinite(z), axis=1)
    if not np.any(ok):
        return {f"zmp_error_{s}_{a}_m": math.nan for s in ("rms", "max") for a in "xy"}
    err = tracking_error(z[ok], reference_zmp(result)[ok])
    out = {}
    for i, a in enumerate("xy"):
        out[f"zmp_error_rms_{a}_m"] = float(err.rms[i])
        out[f"zmp_error_max_{a}_m"] = float(err.max[i])
    return out


def com_tracking(result: WalkResult) -> dict[str, float]:
    """Measured CoM against the controller's CoM target [m] (RMS and max per axis x, y, z)."""
    if len(result) == 0:
        return {f"com_error_{s}_{a}_m": math.nan for s in ("rms", "max") for a in "xyz"}
    e = result.com - result.com_target
    out = {}
    for i, a in enumerate("xyz"):
        out[f"com_error_rms_{a}_m"] = float(np.sqrt(np.mean(e[:, i] ** 2)))
        out[f"com_error_max_{a}_m"] = float(np.max(np.abs(e[:, i])))
    return out


def walk_summary(
    result: WalkResult,
    jerk_filter: JerkFilter | None = None,
    jerk_bound: float = JERK_BOUND,
    min_steps: int = MIN_STEPS,
) -> dict[str, Any]:
    """The headline numbers of a walk and whether the paper's claims hold (JSON-friendly).

    Keys include ``generator``, ``fell``, ``time_of_fall``, ``fall_reason``, ``steps_completed``,
    ``distance_m``, ``max_abs_jerk`` (max over x and y of the measured jerk, m/s^3, with
    ``max_abs_jerk_{x,y}``), ``zmp_inside_fraction``, ``zmp_margin_min_ss_m``, ZMP and CoM
    tracking errors, ``wall_time_s``, ``real_time_factor``, ``com_height_m``, ``jerk_filter``,
    and ``claims``: ``walks_min_steps_without_falling``, ``zmp_inside_in_single_support``,
    ``jerk_within_bound`` (each a bool).
    """
    jf = jerk_filter or JerkFilter()
    jerk = measured_jerk(result, jf)
    with np.errstate(invalid="ignore"):
        jmax = np.nanmax(np.abs(jerk), axis=0) if np.any(np.isfinite(jerk)) else np.full(2, np.nan)
    ss = single_support(result)
    margins = zmp_margins(result)
    inside = zmp_inside_fraction(result)
    planned_jerk = np.max(np.abs(result.trajectory.com_jerk), axis=0)
    out: dict[str, Any] = {
        "generator": result.generator,
        "fell": bool(result.fell),
        "time_of_fall": result.time_of_fall,
        "fall_reason": result.fall_reason,
        "completed": bool(result.completed),
        "steps_completed": int(result.steps_completed),
        "steps_planned": int(result.plan.n_swings),
        "distance_m": float(result.distance_m),
        "simulated_time_s": result.duration,
        "max_abs_jerk": float(np.max(jmax)),
        "max_abs_jerk_x": float(jmax[0]),
        "max_abs_jerk_y": float(jmax[1]),
        "planned_max_abs_jerk_x": float(planned_jerk[0]),
        "planned_max_abs_jerk_y": float(planned_jerk[1]),
        "jerk_bound": float(jerk_bound),
        "jerk_filter": jf.describe(result.physics_dt),
        "zmp_inside_fraction": inside,
        "zmp_inside_fraction_contact_ss": zmp_inside_fraction_contact_ss(result),
        "zmp_margin_min_ss_m": float(np.min(margins[ss])) if np.any(ss) else math.nan,
        **zmp_tracking(result),
        **com_tracking(result),
        "wall_time_s": float(result.wall_time_s),
        "real_time_factor": float(result.real_time_factor),
        "com_height_m": float(result.com_height),
        "generator_dt_s": result.generator_dt,
        "physics_dt_s": result.physics_dt,
        "ik_dt_s": result.ik_dt,
        "swing_height_m": result.swing_height,
    }
    out["claims"] = {
        "walks_min_steps_without_falling": bool(
            result.completed and not result.fell and result.steps_completed >= min_steps
        ),
        "zmp_inside_in_single_support": bool(inside == 1.0),
        "jerk_within_bound": bool(np.all(jmax <= jerk_bound)),
    }
    return {k: plain(v) for k, v in out.items()}
