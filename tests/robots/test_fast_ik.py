"""The float leg IK (``LegKinematics.leg_ik``) against its numpy form (``leg_ik_reference``):
the same angles bit for bit, and the same errors, so that walks do not move."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.robots.base import UnreachableError
from zmpbench.robots.hoap2 import params
from zmpbench.robots.hoap2.kinematics import LEGS


def _outcome(fn, side: str, pose: np.ndarray):
    try:
        return ("ok", fn(side, pose).tobytes())
    except UnreachableError as exc:
        return ("unreachable", str(exc))
    except ValueError as exc:
        return ("value", str(exc))


def _random_pose(rng: np.random.Generator, side: str, spread_deg: float) -> np.ndarray:
    lim = params.leg_limits_deg(side)
    q = [
        math.radians(rng.uniform(lim[k][0] - spread_deg, lim[k][1] + spread_deg))
        for k in params.LEG_JOINT_SUFFIXES
    ]
    pose = LEGS.leg_fk(side, q)
    pose[:3, 3] += rng.normal(0.0, 0.01, 3)  # some targets out of reach, some not exact
    return pose


@pytest.mark.parametrize("side", ["R", "L"])
def test_float_ik_is_the_numpy_ik_bit_for_bit(side: str) -> None:
    rng = np.random.default_rng(12)
    kinds = set()
    for _ in range(3000):
        pose = _random_pose(rng, side, spread_deg=5.0)
        fast, ref = _outcome(LEGS.leg_ik, side, pose), _outcome(LEGS.leg_ik_reference, side, pose)
        assert fast == ref
        kinds.add(fast[0])
    assert kinds == {"ok", "unreachable"}  # both branches were compared


def test_float_ik_is_the_numpy_ik_on_the_fig9_walk() -> None:
    from zmpbench.sim import paper_plan
    from zmpbench.sim.controller import SIDES, WalkingController
    from zmpbench.sim.settings import WalkSettings

    c = WalkingController(paper_plan(), "convolution_sum", settings=WalkSettings())
    ahead = np.array([c.sole_ahead, 0.0, 0.0])
    for k in range(0, len(c.knot_q), 7):
        rt = c.knot_pelvis_rot[k].T
        for foot in ("right", "left"):
            pos, rot = c.knot_feet[foot][0][k], c.knot_feet[foot][1][k]
            pose = np.eye(4)
            pose[:3, :3], pose[:3, 3] = rt @ rot, rt @ (pos - rot @ ahead - c.knot_pelvis[k])
            side = SIDES[foot]
            assert LEGS.leg_ik(side, pose).tobytes() == LEGS.leg_ik_reference(side, pose).tobytes()


def test_float_ik_rejects_what_the_numpy_ik_rejects() -> None:
    good = LEGS.leg_fk("R", [0.0, 0.0, -0.3, 0.6, -0.3, 0.0])
    skew = good.copy()
    skew[:3, :3] *= 1.001  # not a rotation
    mirror = good.copy()
    mirror[:3, 0] *= -1.0  # det -1
    for pose in (skew, mirror):
        assert _outcome(LEGS.leg_ik, "R", pose) == _outcome(LEGS.leg_ik_reference, "R", pose)
        with pytest.raises(ValueError, match="proper rotation"):
            LEGS.leg_ik("R", pose)
    with pytest.raises(ValueError, match="4x4"):
        LEGS.leg_ik("R", np.eye(3))
