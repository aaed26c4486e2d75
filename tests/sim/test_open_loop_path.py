"""The open-loop walk's hot path (``WalkLoop._advance_open``, ``World.step_record``) against the
general loop, on every engine: the same arrays, the same fall, bit for bit. A no-op ``on_step``
sends a walk through the general loop (it reads a ``Measurement`` after every step)."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench.sim import paper_plan, simulate_walk
from zmpbench.sim.settings import ENGINES, WalkSettings

ARRAYS = ("zmp", "com", "joint_angles", "joint_torques", "pad_forces", "pad_positions",
          "sole_positions", "contact")  # fmt: skip

CASES = {
    "plain": {},
    "upper body locked": {"servo.lock_upper_body": True},
    "upper body servoed": {"servo.lock_upper_body": False},
    # every per-step input the open path handles: a push, noisy and biased sensors, latency,
    # targets every few steps
    "disturbed": {
        "disturbances.pushes": [{"start": 0.6, "duration": 0.05, "force": (8.0, -5.0, 0.0)}],
        "disturbances.sensor_noise_n": 0.5, "disturbances.sensor_bias_n": 0.2,
        "disturbances.servo_latency_ticks": 2, "timing.control_dt": 0.005,
    },
    "falls": {"disturbances.pushes": [{"start": 0.5, "duration": 0.1, "force": (0.0, 150.0, 0.0)}]},
}  # fmt: skip


def _walk(engine: str, changes: dict, general: bool):
    settings = WalkSettings().replace({"engine": engine, "timing.max_time": 1.5, **changes})
    on_step = (lambda t, world: None) if general else None
    return simulate_walk(paper_plan(), "convolution_sum", settings=settings, on_step=on_step)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_open_loop_path_is_the_general_loop_bit_for_bit(engine: str, case: str) -> None:
    fast, general = _walk(engine, CASES[case], False), _walk(engine, CASES[case], True)
    for name in ARRAYS:
        a, b = np.asarray(getattr(fast, name)), np.asarray(getattr(general, name))
        assert a.tobytes() == b.tobytes(), name
    assert (fast.fell, fast.time_of_fall, fast.fall_reason, fast.steps_completed) == (
        general.fell, general.time_of_fall, general.fall_reason, general.steps_completed
    )  # fmt: skip
    if case == "falls":
        assert fast.fell  # the fall branch was compared
    else:
        assert not fast.fell and np.isfinite(fast.zmp).any()
