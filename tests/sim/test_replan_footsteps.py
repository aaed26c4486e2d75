"""Re-planning a generator that chooses footsteps (herdt_mpc), without physics: the session plans
from the given plan's reference, not from the reference of the footsteps it chose."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from zmpbench.sim import paper_plan
from zmpbench.sim.controller import WalkingController, reference_in_frame
from zmpbench.sim.loop import OnlineTargets


@pytest.mark.slow
def test_replanning_without_a_tracking_error_is_the_plan():
    """Fed the commanded state at every tick (an estimate equal to the commanded pose's model
    CoM), the re-planning session gives back the open-loop CoM to 1e-9 m. It is built from the
    given plan's reference: the chosen footsteps' reference has a lower mean velocity (by more
    than 10 mm/s here; 0.037 against 0.063 m/s measured on the 8-step paper walk), from which the
    session planned another walk."""
    ctrl = WalkingController(paper_plan(n_steps=4), "herdt_mpc")
    assert ctrl.generator_reference.plan.footsteps[2].position[0] == pytest.approx(0.1)
    frame = ctrl.segment_frames()[0][2]
    gen, model = ctrl.generator, ctrl.model
    speeds = []
    for ref in (ctrl.generator_reference, ctrl.reference):
        local = reference_in_frame(ref, frame)
        speeds.append(gen.session(local, model, gen.setup(model, ref.dt)).walk.velocity[0])
    assert speeds[0] > speeds[1] + 0.01
    targets = OnlineTargets(ctrl, replan=True)
    com0 = np.array(ctrl.trajectory.com)
    for k in range(0, targets.n, targets.period):
        t = k * targets.dt
        targets.replan(k, SimpleNamespace(com=targets.pose_com(t), com_velocity=np.zeros(3)))
    np.testing.assert_allclose(targets.rows["com"], com0, rtol=0, atol=1e-9)
