"""Saved states (issue 13): a walk restored from a snapshot taken before a push gives exactly the
numbers of the uninterrupted walk, on both engines, even after another walk ran from the same
snapshot in between (``World.save_state``/``restore_state``, ``WalkLoop.snapshot``/``restore``)."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.sim import simulate_walk
from zmpbench.sim.disturbances import ImpulsePush
from zmpbench.sim.settings import WalkSettings
from zmpbench.sim.walk import paper_plan
from zmpbench.sim.walk_session import WalkSession

PLAN = paper_plan(n_steps=1)
PUSH = ImpulsePush(0.8, 30.0, 0, "mid_single")
OTHER = ImpulsePush(3.0, 200.0, 0, "mid_single")  # a different walk from the same snapshot
FIELDS = ("zmp", "com", "com_target", "joint_angles", "joint_torques", "pad_forces",
          "sole_positions", "pad_positions", "contact")  # fmt: skip


def _round_trip(generator: str, changes: dict) -> None:
    settings = WalkSettings().replace({**changes, "timing.max_time": 2.6,
                                       "disturbances.impulses": (PUSH,)})  # fmt: skip
    whole = simulate_walk(PLAN, generator, settings=settings)
    with WalkSession(PLAN, generator, settings=settings) as ws:
        push = ws.to_pushes([PUSH])[0]
        ws.run_until(push.start - 0.01)
        snap = ws.snapshot()
        ws.set_pushes(ws.to_pushes([OTHER]))
        ws.run_until(push.start + 0.4)  # changes the world, the loop and the generator state
        ws.restore(snap)
        ws.set_pushes([push])
        out = ws.run_until()
        rec = ws.record()
    k = rec.steps_done
    assert k == len(whole.times) and out.reason == whole.fall_reason
    for name in FIELDS:
        a, b = getattr(whole, name), getattr(rec, name)[:k]
        assert np.array_equal(a, b, equal_nan=True), name
    assert rec.replans == whole.replans


@pytest.mark.slow
def test_pybullet_open_loop_round_trip():
    _round_trip("convolution_sum", {"engine": "pybullet"})


@pytest.mark.slow
def test_mujoco_replan_and_stabilizer_round_trip():
    # the MPC's session (its DAQP workspace), the estimator's filter and the stabilizer's state
    _round_trip("linear_mpc", {"engine": "mujoco", "feedback.mode": "replan",
                               "feedback.stabilizer": "com_zmp"})  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_foreign_tokens_are_refused(engine):
    settings = WalkSettings().replace({"engine": engine, "timing.max_time": 0.05})
    with WalkSession(PLAN, "convolution_sum", settings=settings) as a, \
            WalkSession(PLAN, "convolution_sum", settings=settings) as b:  # fmt: skip
        with pytest.raises(ParameterError):
            b.world.restore_state(a.world.save_state())
        with pytest.raises(ParameterError):
            b.restore(a.snapshot())
        with pytest.raises(ParameterError):
            a.run_until(-1.0)
