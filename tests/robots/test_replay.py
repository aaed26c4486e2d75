"""Replay of the walk recorded on the real HOAP-2 (needs ../shared or ZMPBENCH_SHARED for the slow test)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.robots.hoap2 import params
from zmpbench.robots.hoap2.kinematics import decompose_zxy, link_poses, rot_x, rot_y, rot_z
from zmpbench.robots.hoap2.replay import (
    RecordedWalkNotFoundError,
    find_recorded_walk,
    main,
    replay,
    webots_to_model,
)

COLUMNS = (
    [f"{s}leg_joint_{k}" for s in "rl" for k in range(1, 7)]
    + [f"{s}arm_joint_{k}" for s in "rl" for k in range(1, 5)]
    + ["body_joint_1"]
)


def test_hip_conversion_keeps_the_thigh_rotation() -> None:
    row = dict.fromkeys(COLUMNS, 0.0)
    row.update(rleg_joint_1=0.1, rleg_joint_2=0.27, rleg_joint_3=-0.82)  # roll 15, pitch 47 deg
    q = webots_to_model(row)
    webots = rot_z(0.1) @ rot_y(-0.82) @ rot_x(0.27)
    model = rot_z(q["rleg_hip_yaw"]) @ rot_x(q["rleg_hip_roll"]) @ rot_y(q["rleg_hip_pitch"])
    np.testing.assert_allclose(model, webots, atol=1e-12)
    assert abs(q["rleg_hip_roll"] - 0.27) > math.radians(1.0)  # the difference is not negligible
    assert decompose_zxy(model) == pytest.approx(
        (q["rleg_hip_yaw"], q["rleg_hip_roll"], q["rleg_hip_pitch"])
    )


def test_arm_and_waist_mapping() -> None:
    """Webots arm joint 1 at +90 deg holds the arms down; the waist sign bends the chest forward."""
    row = dict.fromkeys(COLUMNS, 0.0)
    row.update(rarm_joint_1=math.pi / 2, larm_joint_1=math.pi / 2)
    f = link_poses(webots_to_model(row))
    for side in "RL":
        shoulder, hand = f[f"{side}ARM1"][:3, 3], f[f"{side}ARMEE"][:3, 3]
        assert hand[2] < shoulder[2] - 0.2 and abs(hand[0] - shoulder[0]) < 0.01
    row.update(body_joint_1=0.5)
    q = webots_to_model(row)
    f = link_poses(q)
    head = f["HEAD2"][:3, 3] - f["TORSO"][:3, 3]
    assert q["waist_pitch"] == 0.5 and head[0] > 0.05  # chest bent forward (+x)
    assert params.WAIST_LIMIT_DEG == (-1.0, 90.0)


def test_missing_csv_is_a_clear_error(tmp_path) -> None:  # noqa: ANN001
    with pytest.raises(RecordedWalkNotFoundError, match="ZMPBENCH_SHARED"):
        replay(tmp_path / "nope.csv")
    assert main(["--csv", str(tmp_path / "nope.csv")]) == 2


@pytest.mark.slow
def test_replay_of_the_recorded_walk() -> None:
    """Measured (docs/hoap2_model.md): 1 step (left touchdown at 1.47 s), falls at 2.17 s.

    The open-loop replay does NOT reproduce the ~19 steps of Webots on this model; this test pins
    what is true, so a model change that improves or breaks it shows up.
    """
    if find_recorded_walk() is None:
        pytest.skip(
            "recorded walk not found: set ZMPBENCH_SHARED or run from the repo root with ../shared"
        )
    r = replay()
    assert r.steps >= 1
    assert r.touchdown_times[0][1] == "L" and 1.2 < r.touchdown_times[0][0] < 1.8
    assert not r.fell or r.fall_time >= 2.0
    assert r.distance > 0.1  # it moved forward before falling
    assert r.zmp["single_support_fraction"] > 0.5
