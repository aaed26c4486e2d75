"""Re-planning a generator that chooses footsteps (herdt_mpc), without physics: the session plans
from the given plan's reference, and a re-planned footstep moves the swing not yet lifted off."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from zmpbench.sim import paper_plan
from zmpbench.sim.controller import WalkingController
from zmpbench.sim.loop import OnlineTargets

PARAMS = {"velocity": (0.09, 0.0)}


@pytest.fixture(scope="module")
def plan():
    return paper_plan(n_steps=4)


def _estimate(targets, t, offset=(0.0, 0.0, 0.0)):
    """An estimate whose CoM is the commanded pose's model CoM plus ``offset``: the re-plan
    then starts from the command plus ``offset`` (OnlineTargets' tracking-error rule)."""
    com = targets.pose_com(t) + np.asarray(offset)
    return SimpleNamespace(com=com, com_velocity=np.zeros(3))


@pytest.mark.slow
def test_replanning_without_a_tracking_error_is_the_plan(plan):
    """Fed the commanded state at every tick, the re-planning session (built from the given
    plan's reference, not from the footsteps it chose) gives back the open-loop CoM to 1e-9 m
    and moves no footstep. Built from the chosen footsteps' reference it walked at 0.037 m/s
    instead of 0.063 (the paper walk, default velocity): a different plan."""
    ctrl = WalkingController(plan, "herdt_mpc", PARAMS)
    assert ctrl.generator_reference.plan.footsteps[2].position[0] == pytest.approx(0.1)
    chosen = ctrl.plan.footsteps
    targets = OnlineTargets(ctrl, replan=True)
    com0 = np.array(ctrl.trajectory.com)
    for k in range(0, targets.n, targets.period):
        targets.replan(k, _estimate(targets, k * targets.dt))
    np.testing.assert_allclose(targets.rows["com"], com0, rtol=0, atol=1e-9)
    assert targets.footstep_moves == 0
    assert ctrl.plan.footsteps == chosen


@pytest.mark.slow
def test_a_replanned_footstep_moves_the_swing_and_its_polygon(plan):
    """A 10 mm sideways CoM error at the last tick before a lift-off moves that swing's landing
    (the footstep the generator chose again): the controller's plan and ZMP reference get it, the
    feet at the landing time are there, and the feet before the tick do not change."""
    ctrl = WalkingController(plan, "herdt_mpc", PARAMS)
    targets = OnlineTargets(ctrl, replan=True)
    b = ctrl.phase_times
    j = 1  # swing 1, to footstep 3
    t_lift, t_land = float(b[2 * j + 2]), float(b[2 * j + 3])
    k_last = int(np.floor((t_lift - 1e-9) / targets.dt / targets.period)) * targets.period
    before = ctrl.plan.footsteps[j + 2].position
    feet0 = {f: (p.copy(), r.copy()) for f, (p, r) in ctrl.all_knot_feet.items()}
    for k in range(0, k_last + 1, targets.period):
        off = (0.0, 0.01, 0.0) if k == k_last else (0.0, 0.0, 0.0)
        targets.replan(k, _estimate(targets, k * targets.dt, off))
    after = ctrl.plan.footsteps[j + 2].position
    assert targets.footstep_moves == 1
    assert np.hypot(after[0] - before[0], after[1] - before[1]) > 1e-3
    foot = ctrl.plan.footsteps[j + 2].foot
    i_land = int(np.searchsorted(ctrl.all_knot_times, t_land + 1e-9))
    np.testing.assert_allclose(ctrl.all_knot_feet[foot][0][i_land], after, atol=1e-12)
    i_now = int(np.searchsorted(ctrl.all_knot_times, k_last * targets.dt - 1e-9))
    for f, (p, _r) in ctrl.all_knot_feet.items():
        np.testing.assert_array_equal(p[:i_now], feet0[f][0][:i_now])
    mid_next = 0.5 * float(b[2 * j + 4] + b[2 * j + 5])  # single support on the moved footstep
    ssp = ctrl.reference.polygon(int(np.searchsorted(ctrl.reference.times, mid_next)))
    assert np.mean(ssp, axis=0) == pytest.approx(after[:2], abs=1e-9)
