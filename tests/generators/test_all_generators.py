"""Properties every registered generator must have (parametrised over the registry)."""

from __future__ import annotations

import numpy as np
import pytest

import zmpbench
from zmpbench import LIPM, FootstepPlan, zmp_reference

GENERATORS = [g for g in zmpbench.list_generators() if not g.startswith("_test")]
H = 0.23  # HOAP-2 walking CoM height order [m]


def _walk(dt: float) -> zmpbench.ZmpReference:
    plan = FootstepPlan.straight_walk(4, 0.08, 0.078, 1.0, 0.0, final_rest=2.0)
    return zmp_reference(plan.with_dsp_from_jerk_bound(20.0, 0.2, H), dt)


@pytest.fixture(scope="module", params=GENERATORS)
def trajectory(request):
    ref = _walk(0.02)
    return zmpbench.get_generator(request.param).generate(ref, LIPM(H))


def test_com_comes_to_rest_over_final_support_point(trajectory):
    """After the final rest the CoM stands still above the final stance midpoint."""
    end = trajectory.reference.plan.support_points()[-1]
    np.testing.assert_allclose(trajectory.com[-1], end, atol=2e-3)
    assert np.max(np.abs(trajectory.com_velocity[-1])) < 1e-2


def test_model_zmp_tracks_reference(trajectory):
    """Each generator's own model ZMP follows the reference within 2 cm RMS on a gentle walk."""
    err = trajectory.zmp - trajectory.reference.zmp
    assert np.sqrt(np.mean(np.sum(err**2, axis=1))) < 0.02


def test_trajectory_shapes_and_metadata(trajectory):
    n = len(trajectory.reference)
    assert trajectory.com.shape == (n, 2)
    assert trajectory.generator in GENERATORS
    assert set(trajectory.params) == set(
        zmpbench.generator_class(trajectory.generator).parameters()
    )


@pytest.mark.parametrize("name", GENERATORS)
def test_deterministic(name):
    """The same configuration gives the same numbers."""
    ref = _walk(0.05)
    a = zmpbench.get_generator(name).generate(ref, LIPM(H))
    b = zmpbench.get_generator(name).generate(ref, LIPM(H))
    np.testing.assert_array_equal(a.com, b.com)
    np.testing.assert_array_equal(a.com_jerk, b.com_jerk)


@pytest.mark.parametrize("name", GENERATORS)
def test_online_matches_offline(name):
    """Tick-by-tick generation gives the offline trajectory (to solver tolerance for the MPC)."""
    ref = _walk(0.05)
    off = zmpbench.get_generator(name).generate(ref, LIPM(H))
    on = zmpbench.get_generator(name).generate(ref, LIPM(H), online=True)
    assert on.online and not off.online
    np.testing.assert_allclose(on.com, off.com, atol=1e-5)
