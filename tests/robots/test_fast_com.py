"""The whole-body CoM (``LegKinematics.whole_body_com``, batched by tree depth) against its first
form from ``link_poses`` (``whole_body_com_reference``): the same CoM bit for bit, so that the
estimator's and the online loop's numbers do not move."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench.robots import get_robot


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


@pytest.mark.parametrize("with_base", [False, True])
def test_com_is_the_reference_bit_for_bit(with_base: bool) -> None:
    kin = get_robot()._kin
    rng = np.random.default_rng(5)
    names = kin.joint_names
    for trial in range(500):
        q = dict(zip(names, rng.uniform(-1.5, 1.5, len(names)).tolist(), strict=True))
        if trial % 2:  # numpy scalars, as a pose built from an array holds
            q = {n: np.float64(v) for n, v in q.items()}
        if trial % 5 == 0:  # missing joints are zero
            q = {n: v for n, v in q.items() if n.startswith(("rleg", "lleg"))}
        base = None
        if with_base:
            base = np.eye(4)
            base[:3, :3], base[:3, 3] = _rotation(rng), rng.normal(0.0, 0.5, 3)
        fast, ref = kin.whole_body_com(q, base), kin.whole_body_com_reference(q, base)
        assert fast.tobytes() == ref.tobytes()


def test_com_of_the_standing_pose_and_links_kept() -> None:
    robot = get_robot()
    kin = robot._kin
    pose = robot.standing_pose()
    assert kin.whole_body_com(pose).tobytes() == kin.whole_body_com_reference(pose).tobytes()
    assert kin.whole_body_com(None).tobytes() == kin.whole_body_com_reference(None).tobytes()
    plan = kin._com_plan
    massive = {lk.name for lk in kin.links if lk.mass > 0.0}
    assert plan.massive.size == len(massive)  # every link with mass is weighed
    assert plan.size < len(kin.links)  # the massless leaves (sole frames, pads) are not placed
    assert plan.total == pytest.approx(kin.total_mass)
