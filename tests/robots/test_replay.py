"""Replay of the walk recorded on the real HOAP-2 (needs ../shared or ZMPBENCH_SHARED for the slow test)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots.hoap2 import params
from zmpbench.robots.hoap2.kinematics import decompose_zxy, link_poses, rot_x, rot_y, rot_z
from zmpbench.robots.hoap2.replay import (
    COMBINATIONS,
    WEBOTS_COMBINATION,
    RecordedWalkNotFoundError,
    find_recorded_walk,
    main,
    replay,
    webots_to_model,
)
from zmpbench.robots.hoap2.replay_report import support_extent
from zmpbench.sim.engine_defaults import PYBULLET_EARLIER_DEFAULT
from zmpbench.sim.settings import WalkSettings

#: PyBullet's sequential-impulse contact at 1 kHz, on which the replay pins below were measured
#: (the default before the direct solver, ``docs/simulation.md``).
SEQUENTIAL_IMPULSE = PYBULLET_EARLIER_DEFAULT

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


def _need_csv() -> None:
    if find_recorded_walk() is None:
        pytest.skip(
            "recorded walk not found: set ZMPBENCH_SHARED or run from the repo root with ../shared"
        )


def test_bad_replay_options_are_typed_errors() -> None:
    with pytest.raises(ParameterError, match="start"):
        replay(start="crouch")
    with pytest.raises(ParameterError, match="wait"):
        replay(wait=-1.0)
    with pytest.raises(ParameterError, match="physics_dt"):
        replay(settings=WalkSettings().replace({"timing.physics_dt": 0.003, "timing.ik_dt": 0.003}))
    with pytest.raises(ParameterError, match="lock_upper_body"):
        replay(settings=WalkSettings().replace({"servo.lock_upper_body": True}))


def test_combinations_cover_sole_contact_and_servo() -> None:
    """Eight combinations; the Webots one takes every contact and servo figure from Webots."""
    assert len(COMBINATIONS) == 8
    w = WalkSettings().replace(COMBINATIONS[WEBOTS_COMBINATION])
    assert (w.contact.sole, w.servo.model) == ("box", "webots")
    assert (w.contact.stiffness, w.contact.damping) == (20000.0, 500.0)


def test_support_extent_of_the_figure() -> None:
    """One foot loaded: its sole rectangle (turned by its yaw); both: their hull; none: NaN."""
    data = {
        "soles": [[[0.0, -0.04, 0.0], [0.1, 0.04, 0.0]]] * 3
        + [[[0.0, 0.0, math.pi / 2], [0.0, 0.0, 0.0]]],
        "force": [[60.0, 0.0], [30.0, 30.0], [0.0, 0.0], [60.0, 0.0]],
        "sole_size": [0.1, 0.06],
        "contact_threshold_n": 7.0,
    }
    ext = support_extent(data)
    np.testing.assert_allclose(ext[0], [[-0.05, 0.05], [-0.07, -0.01]], atol=1e-12)
    np.testing.assert_allclose(ext[1], [[-0.05, 0.15], [-0.07, 0.07]], atol=1e-12)
    assert np.isnan(ext[2]).all()
    np.testing.assert_allclose(ext[3], [[-0.03, 0.03], [-0.05, 0.05]], atol=1e-12)


@pytest.mark.slow
def test_replay_webots_combination_at_5_ms_plays_to_the_end(tmp_path) -> None:  # noqa: ANN001
    """Measured (docs/simulation.md, replay): with every contact and servo figure from Webots
    (box sole, 20 kN/m and 500 N s/m per contact point, P = 10 1/s servo clipped at 5 rad/s and
    9 N m) and a 5 ms physics step, the recorded walk plays to its end: 20 touchdowns, 1.88 m,
    heading drift 12 deg (Webots: about 19 steps). This is a pin, not a robustness claim: at 1,
    2, 2.5 and 10 ms the same replay falls (the next test). The figure is drawn from its JSON.
    Measured on PyBullet's sequential-impulse solver (:data:`SEQUENTIAL_IMPULSE`)."""
    _need_csv()
    png = tmp_path / "replay.png"
    argv = ["--combination", WEBOTS_COMBINATION, "--set", "timing.physics_dt=0.005",
            "--set", "timing.ik_dt=0.005", "--figure", str(png)]  # fmt: skip
    argv += [a for k, v in SEQUENTIAL_IMPULSE.items() if k != "timing.physics_dt"
             for a in ("--set", f"{k}={v}")]  # fmt: skip
    assert main(argv) == 0 and png.stat().st_size > 10_000
    r = json.loads(png.with_suffix(".json").read_text())["figure_row"]
    assert r["settings"]["timing.physics_dt"] == 0.005 and r["settings"]["servo.model"] == "webots"
    assert not r["fell"] and r["duration_s"] == pytest.approx(26.0, abs=0.1)
    assert 18 <= r["steps"] <= 21
    assert r["distance_m"] > 1.5 and abs(r["heading_deg"]) < 20.0
    feet = [f for _, f in r["touchdowns"]]
    assert feet[0] == "L" and all(a != b for a, b in zip(feet, feet[1:], strict=False))


@pytest.mark.slow
def test_replay_webots_combination_on_mujoco_at_1_khz_plays_to_the_end(tmp_path) -> None:  # noqa: ANN001
    """Measured (docs/simulation.md, replay): on MuJoCo at the project's 1 kHz, the Webots
    combination (every contact and servo figure from the Webots files, none tuned) plays the
    recorded walk to its end: 20 touchdowns alternating from the left foot, 1.94 m, heading
    drift about 1 deg (Webots: about 19 steps). The committed ``figures/replay.json`` (and its
    PNG, drawn from it) is what this run gives."""
    from analysis.json_check import differences

    _need_csv()
    png = tmp_path / "replay.png"
    argv = ["--combination", WEBOTS_COMBINATION, "--set", "engine=mujoco", "--figure", str(png)]
    assert main(argv) == 0 and png.stat().st_size > 10_000
    doc = json.loads(png.with_suffix(".json").read_text())
    r = doc["figure_row"]
    assert r["settings"]["engine"] == "mujoco" and r["settings"]["servo.model"] == "webots"
    assert not r["fell"] and r["duration_s"] == pytest.approx(26.0, abs=0.1)
    assert 18 <= r["steps"] <= 21 and r["distance_m"] > 1.8 and abs(r["heading_deg"]) < 5.0
    feet = [f for _, f in r["touchdowns"]]
    assert feet[0] == "L" and all(a != b for a, b in zip(feet, feet[1:], strict=False))
    committed = Path(__file__).parents[2] / "figures" / "replay.json"
    assert differences(json.loads(committed.read_text()), doc) == []


@pytest.mark.slow
def test_replay_at_1_khz_falls_in_the_first_right_swing() -> None:
    """Measured at the project's 1 kHz on the Webots combination: the left foot unloads at
    0.3 s (the recording lifts it at about 0.5 s), lands at 1.42 s (recording: about 1.3 s),
    and the robot falls outward over it at 1.99 s during the first right swing. Pinned so a
    model change that improves or breaks it shows up. Measured on PyBullet's sequential-impulse
    solver (:data:`SEQUENTIAL_IMPULSE`)."""
    _need_csv()
    r = replay(
        settings=WalkSettings().replace({**COMBINATIONS[WEBOTS_COMBINATION], **SEQUENTIAL_IMPULSE})
    )
    assert r.fell and 1.5 < r.fall_time < 2.5
    assert r.touchdown_times[0][1] == "L" and 1.3 < r.touchdown_times[0][0] < 1.6
