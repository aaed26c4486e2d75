"""What one step with the plan's timing could add to the ankle's bound
(:mod:`analysis.robustness.step_bound`): the LIPM capture point's equation, the footstep box and
the paper walk's landings."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from analysis.robustness.bounds import impulse_bound, walking_bound
from analysis.robustness.step_bound import (
    landing_room,
    one_step_bound,
    push_bounds,
    room_in_box,
)
from zmpbench.errors import ParameterError

M, H, G = 7.12, 0.236, 9.81
OMEGA = math.sqrt(G / H)


@given(
    d=st.floats(0.0, 0.05), r=st.floats(0.0, 0.2), t=st.floats(0.0, 1.5),
)  # fmt: skip
def test_one_step_bound_is_the_capture_points_growth(d, r, t):
    """At the bound, the capture point's excess over the ankle's reach, ``J / (m omega) - d``,
    grown for ``T`` by the LIPM (``xi' = omega (xi - p)`` with the ZMP on the edge), is the
    landing's room ``r`` exactly; with no room it is the ankle bound."""
    j = one_step_bound(M, OMEGA, d, r, t)
    excess = j / (M * OMEGA) - d
    assert excess * math.exp(OMEGA * t) == pytest.approx(r, rel=1e-9, abs=1e-12)
    assert one_step_bound(M, OMEGA, d, 0.0, t) == pytest.approx(impulse_bound(M, H, d, G))
    if r > 1e-6:  # a later landing captures less (r above round-off)
        assert one_step_bound(M, OMEGA, 0.0, r, t + 0.1) < one_step_bound(M, OMEGA, 0.0, r, t)


@given(
    x=st.floats(-0.1, 0.1), y=st.floats(0.08, 0.18), a=st.floats(0.0, 2 * math.pi),
)  # fmt: skip
def test_room_in_box_reaches_the_boundary_and_no_further(x, y, a):
    box_x, box_y = (-0.1045, 0.1045), (0.0741, 0.1872)
    u = np.array([math.cos(a), math.sin(a)])
    rel = np.array([x, y])
    s = room_in_box(rel, u, box_x, box_y)
    end = rel + s * u
    assert box_x[0] - 1e-9 <= end[0] <= box_x[1] + 1e-9
    assert box_y[0] - 1e-9 <= end[1] <= box_y[1] + 1e-9
    beyond = rel + (s + 1e-6) * u
    assert not (box_x[0] <= beyond[0] <= box_x[1] and box_y[0] <= beyond[1] <= box_y[1])
    assert room_in_box(np.array([0.2, 0.1]), u, box_x, box_y) == 0.0  # outside already


@pytest.fixture(scope="module")
def paper_walk():
    from zmpbench.sim import paper_plan
    from zmpbench.sim.controller import WalkingController

    return WalkingController(paper_plan(n_steps=6), "linear_mpc")


def test_the_paper_walks_forward_step_leaves_the_reach_its_remainder(paper_walk):
    """The 0.1 m step forward leaves the leg's 104.5 mm reach (HOAP-2's footstep box) 4.5 mm to
    move the landing forward, and the step's length to move it back to the box's rear."""
    ctrl = paper_walk
    swing = ctrl.plan.n_swings // 2
    fs = ctrl.plan.footsteps
    step = fs[swing + 2].position[0] - fs[swing + 1].position[0]
    region = ctrl.robot.footstep_region()
    assert landing_room(ctrl, swing, 0.0) == pytest.approx(region.x[1] - step, abs=1e-12)
    assert landing_room(ctrl, swing, 180.0) == pytest.approx(step - region.x[0], abs=1e-12)


def test_push_bounds_add_the_step_to_the_ankle_bound(paper_walk):
    """The ankle part is the study's walking bound; the step's part grows as the push comes
    nearer the landing: late in the single support it is more than ten times an early push's."""
    ctrl = paper_walk
    swing = ctrl.plan.n_swings // 2
    b = ctrl.plan.phase_times()
    ss0, ss1 = float(b[2 * swing + 2]), float(b[2 * swing + 3])
    early = push_bounds(ctrl, swing, ss0 + 0.2 * (ss1 - ss0), 180.0)
    late = push_bounds(ctrl, swing, ss0 + 0.9 * (ss1 - ss0), 180.0)
    assert early["ankle_ns"] == walking_bound(ctrl, ss0 + 0.2 * (ss1 - ss0), 180.0)[0]
    assert late["t_left_s"] == pytest.approx(0.1 * (ss1 - ss0))
    assert late["one_step_ns"] - late["ankle_ns"] > 10 * (early["one_step_ns"] - early["ankle_ns"])


@pytest.mark.parametrize(
    "args", [(0.0, OMEGA, 0.01, 0.1, 0.5), (M, -1.0, 0.01, 0.1, 0.5), (M, OMEGA, 0.01, 0.1, -0.1),
             (M, OMEGA, float("nan"), 0.1, 0.5)],
)  # fmt: skip
def test_bad_inputs_are_named(args):
    with pytest.raises(ParameterError):
        one_step_bound(*args)
