"""Footstep plans and the jerk-bounded DSP (seed paper Sec. II-C, Eqs. 9-12)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench import (
    Footstep,
    FootstepPlan,
    JerkBoundError,
    PlanError,
    dsp_duration,
    max_zmp_speed,
)


def test_paper_example_zmp_speed_and_dsp():
    """Seed paper Sec. II-C: H = 0.313 m, 0.2 m/s, g = 9.8066, 20 m/s^3 -> 0.438 m/s; the first
    step 0 -> 0.08 m -> t_DSP = 183 ms (0.4383 m/s and 182.5 ms to four figures)."""
    v = max_zmp_speed(0.313, 20.0, 0.2, 9.8066)
    assert v == pytest.approx(0.4383, abs=5e-5)
    t = dsp_duration(0.08, 0.0, 0.313, 20.0, 0.2, 9.8066)
    assert t == pytest.approx(0.1825, abs=5e-5)


def test_dsp_takes_the_larger_axis():
    """Eqs. 11-12: the larger of the x and y requirements is the DSP."""
    t = dsp_duration(0.02, -0.1, 0.313, 20.0, 0.2)
    assert t == pytest.approx(0.1 / max_zmp_speed(0.313, 20.0, 0.2))


def test_infeasible_jerk_bound_is_a_typed_error_saying_why():
    """(H/g) * 5 = 0.16 m/s < 0.2 m/s: Eq. 9 has no positive ZMP speed."""
    with pytest.raises(JerkBoundError, match=r"max_jerk = 5\.0.*no positive ZMP speed") as exc:
        max_zmp_speed(0.313, 5.0, 0.2)
    assert exc.value.value == 5.0
    assert isinstance(exc.value, ValueError)
    with pytest.raises(JerkBoundError):
        dsp_duration(0.1, 0.0, 0.313, 6.0, 0.2)


def test_straight_walk_structure():
    plan = FootstepPlan.straight_walk(4, 0.1, 0.078, 1.5, 0.2)
    assert plan.n_swings == 5  # 4 forward steps and the closing one
    feet = [f.foot for f in plan.footsteps]
    assert all(a != b for a, b in zip(feet, feet[1:], strict=False))
    xs = [f.position[0] for f in plan.footsteps]
    assert xs == pytest.approx([0, 0, 0.1, 0.2, 0.3, 0.4, 0.4])
    np.testing.assert_allclose(plan.step_durations(), 1.5)
    times = plan.phase_times()
    assert np.all(np.diff(times) >= 0)
    assert plan.duration == pytest.approx(1.0 + 5 * 1.5 + 0.2 + 1.0)
    np.testing.assert_allclose(plan.support_points()[-1], [0.4, 0.0], atol=1e-12)


def test_dsp_from_jerk_bound_keeps_step_duration_and_bound():
    H = 0.23
    plan = FootstepPlan.straight_walk(6, 0.1, 0.078, 1.5, 0.0)
    bounded = plan.with_dsp_from_jerk_bound(20.0, 0.2, H)
    np.testing.assert_allclose(bounded.step_durations(), 1.5)
    v = max_zmp_speed(H, 20.0, 0.2)
    delta = np.abs(np.diff(bounded.support_points(), axis=0))
    speeds = delta / np.asarray(bounded.dsp_durations)[:, None]
    assert np.max(speeds) == pytest.approx(v)  # the binding transfer sits at the bound
    assert bounded.zmp_speed_limit == pytest.approx((v, v))


def test_dsp_longer_than_step_is_rejected():
    plan = FootstepPlan.straight_walk(3, 0.1, 0.078, 0.3, 0.0)
    with pytest.raises(PlanError, match=r"dsp_durations\[\d\].*single support would vanish"):
        plan.with_dsp_from_jerk_bound(20.0, 0.2, 0.23, peak_factor=4.0)


def _stance():
    return [Footstep("right", (0, -0.04, 0)), Footstep("left", (0, 0.04, 0))]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(ssp_durations=(-1.0,), dsp_durations=(0.1, 0.1)), r"ssp_durations\[0\] = -1\.0"),
        (dict(ssp_durations=(0.0,), dsp_durations=(0.1, 0.1)), r"ssp_durations\[0\] = 0\.0"),
        (dict(ssp_durations=(1.0,), dsp_durations=(0.1, math.nan)), r"dsp_durations\[1\] = nan"),
        (dict(ssp_durations=(1.0,), dsp_durations=(-0.1, 0.1)), r"dsp_durations\[0\] = -0\.1"),
        (dict(ssp_durations=(1.0, 1.0), dsp_durations=(0.1, 0.1)), r"len\(ssp_durations\) = 2"),
        (dict(ssp_durations=(1.0,), dsp_durations=(0.1,)), r"len\(dsp_durations\) = 1"),
        (
            dict(ssp_durations=(1.0,), dsp_durations=(0.1, 0.1), final_rest=math.inf),
            r"final_rest = inf",
        ),
        (
            dict(ssp_durations=(1.0,), dsp_durations=(0.1, 0.1), initial_rest=-2),
            r"initial_rest = -2",
        ),
    ],
)
def test_plan_timing_validation(kwargs, match):
    steps = [*_stance(), Footstep("right", (0.1, -0.04, 0))]
    with pytest.raises(PlanError, match=match):
        FootstepPlan(footsteps=steps, **kwargs)


def test_feet_must_alternate():
    steps = [*_stance(), Footstep("left", (0.1, 0.04, 0))]
    with pytest.raises(PlanError, match=r"footsteps\[2\]\.foot = 'left'.*alternate"):
        FootstepPlan(steps, (1.0,), (0.1, 0.1))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(foot="middle", position=(0, 0, 0)), r"foot = 'middle'"),
        (dict(foot="left", position=(0, math.nan, 0)), r"position = .*3 finite numbers"),
        (dict(foot="left", position=(0, 0)), r"position = .*3 finite numbers"),
        (dict(foot="left", position=(0, 0, 0), yaw=math.inf), r"yaw = inf"),
    ],
)
def test_footstep_validation(kwargs, match):
    with pytest.raises(PlanError, match=match):
        Footstep(**kwargs)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((0, 0.1, 0.078, 1.5), r"n_steps = 0.*integer >= 1"),
        ((2.5, 0.1, 0.078, 1.5), r"n_steps = 2\.5.*integer"),
        ((3, 0.1, -0.078, 1.5), r"step_width = -0\.078"),
        ((3, 0.1, 0.078, 0.0), r"step_duration = 0\.0"),
        ((3, math.nan, 0.078, 1.5), r"step_length = nan"),
    ],
)
def test_straight_walk_validation(args, match):
    with pytest.raises(PlanError, match=match):
        FootstepPlan.straight_walk(*args)


def test_straight_walk_dsp_must_leave_single_support():
    with pytest.raises(PlanError, match=r"dsp_duration = 1\.5.*< step_duration"):
        FootstepPlan.straight_walk(3, 0.1, 0.078, 1.5, 1.5)
